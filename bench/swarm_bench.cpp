// A crowded swarm (docs/swarm.md): N robots on a jittered hexagonal lattice at spacing 1.1 · 2R, every robot
// heading for the swarm's centre, the thesis's activation range of 2 m (the first two rings, about 12
// neighbours). BM_SwarmFilterStep/N: one whole-swarm step of the safety filters — for every robot, the
// estimates of its neighbours (the truth: no estimator) and filter_velocity_neighbours over them — with the
// neighbour lists given; BM_NeighbourSearch/N: the lists themselves (NeighbourGrid::build). One core.
// BM_SwarmClosedLoopStep/N/threads: one step of the N-robot simulator (neighbours, an EKF per neighbour
// within the 4 m sensing range, one filter per robot, plants) on a random swap at the density of
// examples/scenarios/swarm50_random_swap.yaml (8 m² per robot), from a run divided by its steps.
// Run: build/<dir>/bench/swarm_bench (numbers in docs/performance.md).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <vector>

#include "relsafe/testing/source_dir.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/sim/neighbour_grid.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"

namespace {
using namespace relsafe;

constexpr double kR = 0.5;           // safety radius: collision iff ‖p_ij‖ < 2R
constexpr double kActivation = 2.0;  // = the sensing range of the neighbour search

struct Swarm {
  std::vector<Pose2> x;
  std::vector<Vec2> position;  // x[i].p, for the grid
  std::vector<Vec2> v_ref;     // body frame
};

Swarm crowded_swarm(int n, std::uint64_t seed) {
  Rng rng(seed);
  Swarm s;
  const double spacing = 1.1 * 2.0 * kR;
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  for (int i = 0; i < n; ++i) {
    const int row = i / cols, col = i % cols;
    const Vec2 p((col + 0.5 * (row % 2)) * spacing + rng.uniform(-0.02, 0.02),
                 row * spacing * std::sqrt(3.0) / 2.0 + rng.uniform(-0.02, 0.02));
    s.x.push_back(Pose2{p, rng.uniform(-3.14159, 3.14159)});
    s.position.push_back(p);
  }
  Vec2 centre = Vec2::Zero();
  for (const Vec2& p : s.position) centre += p / n;
  for (const Pose2& xi : s.x) {
    const Vec2 to_centre = centre - xi.p;
    const Vec2 dir = to_centre.norm() > 1e-9 ? Vec2(to_centre.normalized()) : Vec2(1.0, 0.0);
    s.v_ref.push_back(rotation(xi.psi).transpose() * (0.4 * dir) +
                      Vec2(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)));
  }
  return s;
}

FilterConfig swarm_config(Family f) {
  FilterConfig cfg;
  cfg.family = f;
  cfg.params = {kR, 0.5, 0.5, 0.05, 0.7072, 0.5, 0.1, 0.0, 16.0, 0.125, 0.02};
  cfg.activation_range = kActivation;
  return cfg;
}

/// One whole-swarm step of the filters; returns the number of infeasible robots.
int filter_step(const Swarm& s, const NeighbourGrid& grid, const FilterConfig& cfg, std::vector<Vec2>& v_out) {
  int infeasible = 0;
  std::array<NeighbourEstimate, kMaxQpHalfPlanes> nb;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const Pose2& xi = s.x[i];
    const Mat2 R_t = rotation(xi.psi).transpose();
    std::size_t k = 0;
    for (const int j : grid.neighbours(static_cast<int>(i))) {
      if (k == nb.size()) break;
      const Vec2 d = s.x[static_cast<std::size_t>(j)].p - xi.p;
      nb[k++] = NeighbourEstimate{R_t * d, Mat2::Zero(), 0.5, d.norm()};
    }
    const NeighbourFilterOutput o = filter_velocity_neighbours(cfg, s.v_ref[i], std::span(nb.data(), k));
    v_out[i] = o.v;
    infeasible += o.feasible ? 0 : 1;
  }
  return infeasible;
}

void swarm_filter_step(benchmark::State& state, Family f) {
  const int n = static_cast<int>(state.range(0));
  const Swarm s = crowded_swarm(n, 20261217);
  NeighbourGrid grid;
  grid.build(s.position, kActivation);
  const FilterConfig cfg = swarm_config(f);
  std::vector<Vec2> v(s.x.size());
  int infeasible = 0;
  for (auto _ : state) {
    infeasible = filter_step(s, grid, cfg, v);
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["neighbours_per_robot"] = static_cast<double>(2 * grid.pair_count()) / n;
  state.counters["infeasible_robots"] = infeasible;
  state.counters["per_robot"] = benchmark::Counter(
      static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_SwarmFilterStep(benchmark::State& state) { swarm_filter_step(state, Family::cor1); }
BENCHMARK(BM_SwarmFilterStep)->Arg(2)->Arg(20)->Arg(100)->Arg(1000);

// The same with Proposition 2 (γ = 0.05): its margin makes the nearest neighbours' half-planes exclude
// v = 0, so many robots' QPs are infeasible and the least-violation fallback runs.
void BM_SwarmFilterStepProp2(benchmark::State& state) { swarm_filter_step(state, Family::prop2); }
BENCHMARK(BM_SwarmFilterStepProp2)->Arg(20)->Arg(100)->Arg(1000);

void BM_NeighbourSearch(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Swarm s = crowded_swarm(n, 20261217);
  NeighbourGrid grid;
  for (auto _ : state) {
    grid.build(s.position, kActivation);
    benchmark::DoNotOptimize(grid.pair_count());
  }
  state.counters["pairs"] = static_cast<double>(grid.pair_count());
}
BENCHMARK(BM_NeighbourSearch)->Arg(2)->Arg(20)->Arg(100)->Arg(1000);

/// A random swap of n robots at 8 m² per robot (two robots: the §4.4.2 pair), §4.4.2 noise, 20 s.
Scenario swarm_scenario(int n) {
  const double half = 0.5 * std::sqrt(8.0 * n);
  const std::string robots =
      n == 2 ? "robots:\n  - {start: [0.1, 3.0, 0.0], goal: [0.0, -3.0, 0.0]}\n"
               "  - {start: [0.0, -3.0, 3.141592653589793], goal: [0.0, 3.0, 3.141592653589793]}\n"
             : "swarm: {layout: random_swap, count: " + std::to_string(n) + ", region: [[" + std::to_string(-half) +
                   ", " + std::to_string(half) + "], [" + std::to_string(-half) + ", " + std::to_string(half) +
                   "]], spacing: 1.5, seed: 7}\nsensing: {range: 4.0}\n";
  return parse_scenario(
             "params: " + relsafe::testing::source_dir() + "/examples/params/thesis-4.4.yaml\n" + robots + R"(
controller: {kind: proportional, Kp: 0.05}
estimator: {Ts: 0.25, Q: 0.0025, V: 0.01, P0: 0.1, init: {kind: sampled}}
noise: {velocity: {kind: uniform, linear: 0.05, angular: 0.05}}
filter: {family: prop2, activation_range: 2.0}
simulation: {duration: 20}
)",
             "bench")
      .front();
}

void BM_SwarmClosedLoopStep(benchmark::State& state) {
  const Scenario sc = swarm_scenario(static_cast<int>(state.range(0)));
  const int threads = static_cast<int>(state.range(1));
  std::uint64_t seed = 1;
  int steps = 0;
  for (auto _ : state) {
    const RunResult r = simulate_run(sc, seed++, nullptr, threads);
    steps += r.summary.steps;
    benchmark::DoNotOptimize(r.summary.min_distance);
  }
  state.counters["time_per_step"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
// N = 20 … 100 on 1 and 2 threads: the crossover that sets RobotWorkers::kMinParallelRobots (a run of
// fewer robots starts no worker, so there the two rows cost the same).
BENCHMARK(BM_SwarmClosedLoopStep)
    ->Args({2, 1})
    ->ArgsProduct({{20, 32, 50, 100}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
