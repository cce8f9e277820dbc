// Replay throughput: rows per second for parsing a UWB log and for running the EKF plus the five
// condition families over it. Run: build/bench/bench/replay_bench (see docs/performance.md).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>

#include "relsafe/testing/source_dir.hpp"
#include "relsafe/sim/replay.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/synthetic_log.hpp"
#include "relsafe/sim/uwb_log.hpp"

namespace {
using namespace relsafe;

struct Fixture {
  Scenario sc;
  std::string path;
  UwbLog log;
  Fixture() {
    sc =
        load_scenario(relsafe::testing::source_dir() + "/examples/scenarios/s442_cor1_vs_prop2.yaml", {{}, "prop2", ""})
            .front();
    sc.duration = 2500.0;  // 10 001 rows
    const RunResult run = simulate_run(sc, 1, true);
    path = (std::filesystem::temp_directory_path() / "relsafe_replay_bench.uwb.csv").string();
    std::ofstream(path) << uwb_log_of_run(sc, run, "");
    log = read_uwb_log(path, sc.params);
  }
};
Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_ParseLog(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(read_uwb_log(f.path, f.sc.params).rows.size());
  state.SetItemsProcessed(state.iterations() * static_cast<long>(f.log.rows.size()));
}
BENCHMARK(BM_ParseLog)->Unit(benchmark::kMillisecond);

/// The synthetic hexagon recording (36 ranges per row, std columns, world truth), 10 000 rows.
struct HexagonFixture {
  ParameterSet ps;
  UwbLog log;
  HexagonFixture() {
    SyntheticLogSpec spec =
        load_synthetic_log_spec(relsafe::testing::source_dir() + "/examples/synthetic/two-robots-hexagon.yaml");
    spec.duration = 10000.0;
    ps = load_parameter_set(spec.params_file);
    const std::string path = (std::filesystem::temp_directory_path() / "relsafe_replay_bench_hexagon.uwb.csv").string();
    {
      std::ofstream out(path);
      write_synthetic_log(spec, ps, "", [&](const std::string& t) { out << t; });
    }
    log = read_uwb_log(path, ps);
  }
};
HexagonFixture& hexagon() {
  static HexagonFixture f;
  return f;
}

// Arguments: gate (0: off, 1: 3 sigma), ranges per row (4: the thesis's simulated log with the thesis's
// estimator; 36: the hexagon recording with the recommended continuous-time estimator).
void BM_Replay(benchmark::State& state) {
  ReplayOptions o;
  o.gate_sigma = state.range(0) ? 3.0 : 0.0;
  const bool hex = state.range(1) == 36;
  if (hex) o.ekf = recommended_log_estimator();
  const UwbLog& log = hex ? hexagon().log : fixture().log;
  const ParameterSet& ps = hex ? hexagon().ps : fixture().sc.params;
  for (auto _ : state) benchmark::DoNotOptimize(replay_log(log, ps, o).report.position_rmse);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(log.rows.size()));
}
BENCHMARK(BM_Replay)->Args({0, 4})->Args({1, 4})->Args({0, 36})->Args({1, 36})->Unit(benchmark::kMillisecond);

}  // namespace
