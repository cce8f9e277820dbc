// Core hot paths: one safety-filter call, one EKF step, one closed-loop step, and the 100-run
// Monte Carlo of §5.2. Run: build/bench/bench/core_bench (see docs/performance.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "relsafe/testing/source_dir.hpp"
#include "relsafe/core/ekf.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"

namespace {
using namespace relsafe;

std::string example(const char* rel) { return relsafe::testing::source_dir() + "/examples/" + rel; }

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
BENCHMARK(BM_FilterCall)
    ->Arg(static_cast<int>(Family::cor1))
    ->Arg(static_cast<int>(Family::prop1))
    ->Arg(static_cast<int>(Family::prop2))
    ->Arg(static_cast<int>(Family::thm6));

// A periodic recording for the EKF benchmarks: robot 1 spins in place once and robot 2 drives twice round a
// circle of 2.5 m about it in kCycle steps, so the noisy ranges (computed once, outside the timed loop) can be
// replayed in a loop without a jump. n tags per robot: 2 on a line (the thesis's), else a regular polygon.
struct EkfRecording {
  static constexpr int kCycle = 1024;
  TagLayout layout;
  std::vector<RangeVector> d;
  Twist2 u1, u2;
  double Ts = 0.25;
  RelState x0;
};

EkfRecording ekf_recording(int tags) {
  EkfRecording r;
  TagMatrix t(2, tags);
  for (int i = 0; i < tags; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * i / tags;
    t.col(i) = tags == 2 ? Vec2(i == 0 ? 0.2 : -0.2, 0.0) : Vec2(0.16 * std::cos(a), 0.16 * std::sin(a));
  }
  r.layout = TagLayout{t, t};
  const double rate = 2.0 * 3.14159265358979323846 / (EkfRecording::kCycle * r.Ts);
  r.u1 = Twist2{Vec2::Zero(), rate};
  r.u2 = Twist2{Vec2(2.5 * 2.0 * rate, 0.0), 2.0 * rate};
  Pose2 a{}, b{Vec2(2.5, 0.0), 1.5707963267948966};
  r.x0 = relative_state(a, b);
  Rng rng(3);
  for (int k = 0; k < EkfRecording::kCycle; ++k) {
    a = integrate_pose(a, r.u1, r.Ts);
    b = integrate_pose(b, r.u2, r.Ts);
    RangeVector d = ranges(relative_state(a, b), r.layout);
    for (Eigen::Index j = 0; j < d.size(); ++j) d(j) += 0.05 * rng.normal();
    r.d.push_back(d);
  }
  return r;
}

// One EKF step = predict + update with the ranges of the next instant. Arguments: tags per robot (2: 4
// ranges, 6: 36), and the estimator: 0 the thesis's (Euler step, per-step Q, one V, joint update: the
// defaults), 1 the same with the DEKF term β = 0.5 (4.30), 2 exact prediction + continuous noise +
// sequential update, 3 the same with a common-mode error, 4 exact + continuous with the joint update, 5 the
// thesis's prediction and noise with the sequential update.
void BM_EkfStep(benchmark::State& state) {
  const EkfRecording rec = ekf_recording(static_cast<int>(state.range(0)));
  const int form = static_cast<int>(state.range(1));
  EkfConfig cfg;
  if (form == 1) cfg.beta = 0.5;
  if (form >= 2) {
    cfg = EkfConfig::continuous_time({{{6.25e-4, 6.25e-4}, {6.25e-4, 6.25e-4}}});
    cfg.range_variance = 0.0025;
  }
  if (form == 3) {
    cfg.range_variance = 0.0015;
    cfg.common_mode_variance = 0.001;
  }
  if (form == 4) cfg.update = EkfUpdate::joint;
  if (form == 5) cfg.update = EkfUpdate::sequential;
  RelativeEkf ekf(rec.layout, cfg, rec.x0 + RelState(0.1, 0.1, 0.05), 0.1 * Mat3::Identity());
  std::size_t k = 0;
  for (auto _ : state) {
    ekf.predict(rec.u1, rec.u2, rec.Ts);
    benchmark::DoNotOptimize(ekf.update(rec.d[k]));
    k = (k + 1) & (EkfRecording::kCycle - 1);
  }
  static const char* const kForms[] = {
      "thesis",           "thesis_dekf",      "continuous_sequential", "continuous_common_mode",
      "continuous_joint", "thesis_sequential"};
  state.SetLabel(std::to_string(rec.layout.num_ranges()) + " ranges, " + kForms[form]);
}
BENCHMARK(BM_EkfStep)
    ->Args({2, 0})
    ->Args({2, 1})
    ->Args({2, 2})
    ->Args({2, 3})
    ->Args({2, 4})
    ->Args({2, 5})
    ->Args({6, 0})
    ->Args({6, 2})
    ->Args({6, 3})
    ->Args({6, 4})
    ->Args({6, 5});

// One closed-loop step of the §4.4.2 scenario (both robots: measurement, 2 EKF updates and
// predictions, 2 controllers, 2 filters, plants), from a full run divided by its step count; /0 with
// the thesis's EKF (the scenario's), /1 with the recommended EkfConfig::continuous_time.
void BM_ClosedLoopStep(benchmark::State& state) {
  Scenario sc = load_scenario(example("scenarios/s442_cor1_vs_prop2.yaml"))[1];
  if (state.range(0) == 1) sc.estimator.ekf = EkfConfig::continuous_time({{{6.25e-4, 6.25e-4}, {6.25e-4, 6.25e-4}}});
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
BENCHMARK(BM_ClosedLoopStep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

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
