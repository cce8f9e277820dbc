// Observability maps (docs/performance.md, "Observability maps"): poses per second of the map kernel
// on one core and on several threads, and the cost of its parts per pose.
//
//   build/bench/bench/observability_bench --benchmark_min_time=2
//
// items_per_second = poses per second (of wall-clock time for the threaded cases: real_time).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "relsafe/testing/source_dir.hpp"
#include "relsafe/sim/params.hpp"
#include "relsafe/core/range_model.hpp"
#include "relsafe/verify/degeneracy.hpp"
#include "relsafe/verify/observability.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::verify;

TagLayout thesis_layout() {
  const ParameterSet ps = load_parameter_set(relsafe::testing::source_dir() + "/examples/params/thesis-4.4.yaml");
  return ps.layout_for(0);
}

/// A full map: 401 × 401 positions (2 cm) × 8 headings = 1.29 M poses, thesis layout.
void BM_ObservabilityMap(benchmark::State& state) {
  const TagLayout L = thesis_layout();
  const MapGrid g = parse_grid_spec("x=-4:4:401,y=-4:4:401,psi=0:315:8");
  MapOptions opt;
  opt.threads = static_cast<int>(state.range(0));
  ObservabilityMap m;  // storage reused across iterations: the kernel's steady-state throughput
  compute_observability_map(L, 0.25 / 3.0, g, opt, m);  // allocate and first-touch outside the timing
  for (auto _ : state) {
    compute_observability_map(L, 0.25 / 3.0, g, opt, m);
    benchmark::DoNotOptimize(m.lambda1.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(g.size()));
  state.counters["threads"] = static_cast<double>(opt.threads);
}
BENCHMARK(BM_ObservabilityMap)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

/// One-shot: a fresh map each time (allocation and first touch of its 44 MB included).
void BM_ObservabilityMapFresh(benchmark::State& state) {
  const TagLayout L = thesis_layout();
  const MapGrid g = parse_grid_spec("x=-4:4:401,y=-4:4:401,psi=0:315:8");
  MapOptions opt;
  opt.threads = 1;
  for (auto _ : state) {
    ObservabilityMap m = compute_observability_map(L, 0.25 / 3.0, g, opt);
    benchmark::DoNotOptimize(m.lambda1.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(g.size()));
}
BENCHMARK(BM_ObservabilityMapFresh)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The same map for a 3 + 3 tag layout (9 ranges per pose), or (argument 6) six antennas per robot on a
/// hexagon of radius 0.16 m (36 ranges per pose).
void BM_ObservabilityMap3x3(benchmark::State& state) {
  TagMatrix t(2, 3);
  t << 0.2, -0.1, -0.1, 0.0, 0.17, -0.17;
  if (state.range(0) == 6) {
    t.resize(2, 6);
    for (int k = 0; k < 6; ++k)
      t.col(k) = 0.16 * Vec2(std::cos(k * 1.0471975511965976), std::sin(k * 1.0471975511965976));
  }
  const TagLayout L{t, t};
  const MapGrid g = parse_grid_spec("x=-4:4:401,y=-4:4:401,psi=0:315:8");
  MapOptions opt;
  opt.threads = 1;
  ObservabilityMap m;
  compute_observability_map(L, 0.25 / 3.0, g, opt, m);  // allocate and first-touch outside the timing
  for (auto _ : state) {
    compute_observability_map(L, 0.25 / 3.0, g, opt, m);
    benchmark::DoNotOptimize(m.lambda1.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(g.size()));
}
BENCHMARK(BM_ObservabilityMap3x3)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond)->UseRealTime();

// ---- parts of the per-pose kernel (one core) ------------------------------------------------------

std::vector<Vec2> positions() {
  std::vector<Vec2> p;
  for (int j = 0; j < 256; ++j)
    for (int i = 0; i < 256; ++i) p.emplace_back(-4.0 + 8.0 * i / 255.0, -4.0 + 8.0 * j / 255.0);
  return p;
}

void BM_PartJacobian(benchmark::State& state) {
  const TagLayout L = rotate_other_tags(thesis_layout(), rotation_degrees(45.0));
  const auto P = positions();
  for (auto _ : state)
    for (const Vec2& p : P) {
      const RangeJacobian H = relative_range_jacobian(RelState(p.x(), p.y(), 0.0), L);
      benchmark::DoNotOptimize(H.data());
    }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(P.size()));
}
BENCHMARK(BM_PartJacobian);

void BM_PartJacobianAndSpectrum(benchmark::State& state) {
  const TagLayout L = rotate_other_tags(thesis_layout(), rotation_degrees(45.0));
  const auto P = positions();
  for (auto _ : state)
    for (const Vec2& p : P) {
      const InformationSpectrum s = information_spectrum(relative_range_jacobian(RelState(p.x(), p.y(), 0.0), L), 0.08);
      benchmark::DoNotOptimize(s);
    }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(P.size()));
}
BENCHMARK(BM_PartJacobianAndSpectrum);

void BM_PartExactFlags(benchmark::State& state) {
  const TagLayout L = rotate_other_tags(thesis_layout(), rotation_degrees(45.0));
  const auto P = positions();
  for (auto _ : state)
    for (const Vec2& p : P) benchmark::DoNotOptimize(degeneracy_flags(tag_points(p, L)));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(P.size()));
}
BENCHMARK(BM_PartExactFlags);

/// For comparison: Eigen's iterative self-adjoint solver on the formed information matrix.
void BM_PartIterativeEigenSolver(benchmark::State& state) {
  const TagLayout L = rotate_other_tags(thesis_layout(), rotation_degrees(45.0));
  const auto P = positions();
  for (auto _ : state)
    for (const Vec2& p : P) {
      const InformationSpectrum s = symmetric_spectrum(information_matrix(RelState(p.x(), p.y(), 0.0), L, 0.08));
      benchmark::DoNotOptimize(s);
    }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(P.size()));
}
BENCHMARK(BM_PartIterativeEigenSolver);

}  // namespace
