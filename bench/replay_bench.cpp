// Replay throughput: rows per second for parsing a UWB log and for running the EKF plus the five
// condition families over it. Run: build/bench/bench/replay_bench (see docs/performance.md).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>

#include "relsafe/sim/replay.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/uwb_log.hpp"

namespace {
using namespace relsafe;

struct Fixture {
  Scenario sc;
  std::string path;
  UwbLog log;
  Fixture() {
    sc = load_scenario(std::string(RELSAFE_SOURCE_DIR) + "/examples/scenarios/s442_cor1_vs_prop2.yaml",
                       {{}, "prop2", ""})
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

void BM_Replay(benchmark::State& state) {
  Fixture& f = fixture();
  ReplayOptions o;
  o.gate_sigma = state.range(0) ? 3.0 : 0.0;
  for (auto _ : state) benchmark::DoNotOptimize(replay_log(f.log, f.sc.params, o).report.position_rmse);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(f.log.rows.size()));
}
BENCHMARK(BM_Replay)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
