// Core hot paths: one safety-filter call, one EKF step, one closed-loop step, and the 100-run
// Monte Carlo of §5.2. Run: build/bench/bench/core_bench (see docs/performance.md).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "relsafe/core/ekf.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"

namespace {
using namespace relsafe;

std::string example(const char* rel) { return std::string(RELSAFE_SOURCE_DIR) + "/examples/" + rel; }

// Random active filter instances (the QP is active and the reference infeasible for the constraint
// in most of them), cycled so that branch prediction does not learn one case.
void BM_FilterCall(benchmark::State& state) {
  const Family fam = static_cast<Family>(state.range(0));
  FilterConfig cfg;
  cfg.family = fam;
  cfg.params = {0.5, 0.5, 0.5, 0.3, 0.7072, 0.5, 0.1, 0.0, 16.0, 0.125, 0.02};
  Rng rng(1);
  constexpr int kN = 1024;
  std::vector<Vec2> p(kN), vref(kN);
  for (int i = 0; i < kN; ++i) {
    const double r = rng.uniform(1.0, 2.0), th = rng.uniform(-3.14159, 3.14159);
    p[i] = r * Vec2(std::cos(th), std::sin(th));
    vref[i] = 0.5 * p[i].normalized() + Vec2(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
  }
  const Mat2 P = 0.01 * Mat2::Identity();
  int i = 0;
  for (auto _ : state) {
    const FilterOutput out = filter_velocity(cfg, vref[i], p[i], 1.5, P);
    benchmark::DoNotOptimize(out.v);
    i = (i + 1) & (kN - 1);
  }
  state.SetLabel(std::string(family_name(fam)));
}
BENCHMARK(BM_FilterCall)->Arg(static_cast<int>(Family::cor1))->Arg(static_cast<int>(Family::prop1))
    ->Arg(static_cast<int>(Family::prop2))->Arg(static_cast<int>(Family::thm6));

// One EKF step = predict (4.26)–(4.27) + update with 4 ranges (4.28)–(4.29).
void BM_EkfStep(benchmark::State& state) {
  TagLayout layout;
  layout.self.resize(2, 2);
  layout.self << 0.2, -0.2, 0.0, 0.0;
  layout.other = layout.self;
  EkfConfig cfg;
  cfg.beta = static_cast<double>(state.range(0)) / 10.0;
  RelState x(0.3, -2.5, 3.0);
  RelativeEkf ekf(layout, cfg, x + RelState(0.1, 0.1, 0.05), 0.1 * Mat3::Identity());
  const Twist2 u1{Vec2(0.1, -0.2), 0.01}, u2{Vec2(-0.1, 0.15), -0.02};
  Rng rng(3);
  for (auto _ : state) {
    ekf.predict(u1, u2, 0.25);
    x += 0.25 * relative_dynamics(x, u1, u2);
    RangeVector d = ranges(x, layout);
    for (Eigen::Index j = 0; j < d.size(); ++j) d(j) += 0.05 * rng.normal();
    benchmark::DoNotOptimize(ekf.update(d));
  }
}
BENCHMARK(BM_EkfStep)->Arg(0)->Arg(5);

// One closed-loop step of the §4.4.2 scenario (both robots: measurement, 2 EKF updates and
// predictions, 2 controllers, 2 filters, plants), from a full run divided by its step count.
void BM_ClosedLoopStep(benchmark::State& state) {
  const Scenario sc = load_scenario(example("scenarios/s442_cor1_vs_prop2.yaml"))[1];
  std::uint64_t seed = 1;
  int steps = 0;
  for (auto _ : state) {
    const RunResult r = simulate_run(sc, seed++, false);
    steps += r.summary.steps;
    benchmark::DoNotOptimize(r.summary.min_distance);
  }
  // Time per closed-loop step (printed with a unit suffix, e.g. "1.2u" = 1.2 µs).
  state.counters["time_per_step"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ClosedLoopStep)->Unit(benchmark::kMillisecond);

// The 100-run Monte Carlo of §5.2 (600 steps each), on 1 and 2 threads, summaries only or with every
// step handed to a sink (as `relsafe simulate` streams its time series).
void BM_MonteCarlo52(benchmark::State& state) {
  const Scenario sc = load_scenario(example("scenarios/s52_prcbf_montecarlo.yaml")).front();
  CampaignOptions o;
  o.runs = 100;
  o.seed = 52;
  o.threads = static_cast<int>(state.range(0));
  struct Sink final : StepSink {
    double sum = 0.0;
    void step(const StepRecord& r, bool) override { benchmark::DoNotOptimize(sum += r.distance); }
  };
  if (state.range(1) != 0) o.step_sink = [](int) -> std::unique_ptr<StepSink> { return std::make_unique<Sink>(); };
  for (auto _ : state) benchmark::DoNotOptimize(run_campaign(sc, o).totals.min_distance);
}
BENCHMARK(BM_MonteCarlo52)->Args({1, 0})->Args({2, 0})->Args({2, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
