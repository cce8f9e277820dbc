// Twin-aware estimator (docs/trust.md): one TwinEkf step (two EKF steps, the motion-evidence test, the
// weight update and the mirroring of the minority) against one plain EKF step; one filter call with two
// hypotheses (two half-planes, the exact multi-half-plane QP) against the one-half-plane filter; and the
// §5.2 Monte Carlo with each estimator. Run: build/<dir>/bench/twin_bench (numbers in docs/performance.md).
#include <benchmark/benchmark.h>

#include <string>

#include "relsafe/testing/source_dir.hpp"
#include "relsafe/core/ekf.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/core/twin_ekf.hpp"

namespace {
using namespace relsafe;

TagLayout thesis_layout() {
  TagLayout layout;
  layout.self.resize(2, 2);
  layout.self << 0.2, -0.2, 0.0, 0.0;
  layout.other = layout.self;
  return layout;
}

template <class Estimator>
void run_steps(benchmark::State& state, Estimator& est, const TagLayout& layout) {
  RelState x(0.3, -2.5, 3.0);
  const Twist2 u1{Vec2(0.1, -0.2), 0.01}, u2{Vec2(-0.1, 0.15), -0.02};
  Rng rng(3);
  for (auto _ : state) {
    est.predict(u1, u2, 0.25);
    x += 0.25 * relative_dynamics(x, u1, u2);
    if (x.head<2>().norm() > 6.0) x.head<2>() *= 0.5;  // stay in range
    RangeVector d = ranges(x, layout);
    for (Eigen::Index j = 0; j < d.size(); ++j) d(j) += 0.1 * rng.normal();
    benchmark::DoNotOptimize(est.update(d));
    benchmark::DoNotOptimize(est.state());
  }
}

void BM_PlainEkfStep(benchmark::State& state) {
  const TagLayout layout = thesis_layout();
  RelativeEkf ekf(layout, EkfConfig{}, RelState(0.4, -2.4, 3.05), 0.1 * Mat3::Identity());
  run_steps(state, ekf, layout);
}
BENCHMARK(BM_PlainEkfStep);

void BM_TwinEkfStep(benchmark::State& state) {
  const TagLayout layout = thesis_layout();
  TwinEkf bank(layout, EkfConfig{}, TwinEkfConfig{}, RelState(0.4, -2.4, 3.05), 0.1 * Mat3::Identity());
  run_steps(state, bank, layout);
}
BENCHMARK(BM_TwinEkfStep);

struct FilterCase {
  Vec2 p, v_ref;
};
std::vector<FilterCase> filter_cases() {
  Rng rng(1);
  std::vector<FilterCase> c(1024);
  for (auto& f : c) {
    const double r = rng.uniform(1.0, 2.0), th = rng.uniform(-3.14159, 3.14159);
    f.p = r * Vec2(std::cos(th), std::sin(th));
    f.v_ref = 0.5 * f.p.normalized() + Vec2(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
  }
  return c;
}
FilterConfig thm6_config() {
  FilterConfig cfg;
  cfg.family = Family::thm6;
  cfg.params = {0.5, 0.5, 0.5, 0.3, 0.7072, 0.5, 0.1, 0.0, 16.0, 0.125, 0.02};
  return cfg;
}

void BM_FilterOneHypothesis(benchmark::State& state) {
  const auto cases = filter_cases();
  const FilterConfig cfg = thm6_config();
  const Mat2 P = 0.01 * Mat2::Identity();
  std::size_t i = 0;
  for (auto _ : state) {
    const FilterOutput out = filter_velocity(cfg, cases[i].v_ref, cases[i].p, 1.5, P);
    benchmark::DoNotOptimize(out.v);
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_FilterOneHypothesis);

// Two hypotheses: the pose and its thesis-layout mirror (p_x, −p_y), both heavy.
void BM_FilterTwoHypotheses(benchmark::State& state) {
  const auto cases = filter_cases();
  const FilterConfig cfg = thm6_config();
  const Mat2 P = 0.01 * Mat2::Identity();
  std::size_t i = 0;
  for (auto _ : state) {
    const std::array<HypothesisEstimate, 2> hs{HypothesisEstimate{cases[i].p, P, 0.6},
                                               HypothesisEstimate{Vec2(cases[i].p.x(), -cases[i].p.y()), P, 0.4}};
    const HypothesesFilterOutput out = filter_velocity_hypotheses(cfg, cases[i].v_ref, hs, 1.5, 0.01);
    benchmark::DoNotOptimize(out.v);
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_FilterTwoHypotheses);

void BM_MultiQpTwoHalfPlanes(benchmark::State& state) {
  const auto cases = filter_cases();
  const Vec2 lo(-0.5, -0.5), hi(0.5, 0.5);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::array<HalfPlane<double>, 2> hp{HalfPlane<double>{cases[i].p, 0.05},
                                              HalfPlane<double>{Vec2(cases[i].p.x(), -cases[i].p.y()), 0.05}};
    benchmark::DoNotOptimize(solve_box_halfplanes_qp(cases[i].v_ref, hp, lo, hi).v);
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_MultiQpTwoHalfPlanes);

// The §5.2 Monte Carlo (100 runs × 600 steps, both robots) with each estimator, one thread.
void BM_Montecarlo52(benchmark::State& state) {
  const auto all = load_scenario(relsafe::testing::source_dir() + "/examples/scenarios/s52_twin_vs_ekf.yaml");
  const Scenario& sc = all[static_cast<std::size_t>(state.range(0))];
  CampaignOptions o;
  o.runs = 100;
  o.seed = 52;
  o.threads = 1;
  for (auto _ : state) benchmark::DoNotOptimize(run_campaign(sc, o).totals.min_distance);
  state.SetLabel(sc.variant);
}
BENCHMARK(BM_Montecarlo52)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
