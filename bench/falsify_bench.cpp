// Falsifier benchmarks (docs/performance.md, "Falsifier"):
//   - time to the first exact-checked counterexample of cor1.boundary on the Example 1 set (target ≤ 50 ms);
//   - falsification of every claim of one parameter set with the default budget (target ≤ 10 s);
//   - the pieces: one claim evaluation in double and with exact derivatives, one exact re-check.
#include <benchmark/benchmark.h>

#include <string>

#include "relsafe/testing/source_dir.hpp"
#include "relsafe/verify/exact.hpp"
#include "relsafe/verify/falsifier.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::verify;

ParameterSet bundled(const std::string& name) {
  return load_parameter_set(relsafe::testing::source_dir() + "/examples/params/" + name + ".yaml");
}

void BM_FirstExactCounterexample_Cor1Boundary_Example1(benchmark::State& state) {
  const Claim claim = make_claim(ClaimId::cor1_boundary, bundled("example1"));
  FalsifierOptions o;
  o.stop_at_first_counterexample = true;
  long evals = 0;
  for (auto _ : state) {
    const ClaimResult r = falsify(claim, o);
    if (r.verdict != Verdict::falsified) state.SkipWithError("no counterexample");
    evals = r.evaluations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["evaluations"] = static_cast<double>(evals);
}
BENCHMARK(BM_FirstExactCounterexample_Cor1Boundary_Example1)->Unit(benchmark::kMillisecond);

void BM_FalsifyEveryClaim(benchmark::State& state, const char* set) {
  const ParameterSet ps = bundled(set);
  const auto ids = all_claim_ids();
  FalsifierOptions o;  // default budget (20000 evaluations per claim), seed 1
  o.threads = static_cast<int>(state.range(0));
  int falsified = 0;
  for (auto _ : state) {
    const std::vector<ClaimResult> rs = falsify_claims(ps, ids, o);
    falsified = 0;
    for (const auto& r : rs) falsified += r.verdict == Verdict::falsified ? 1 : 0;
  }
  state.counters["claims"] = static_cast<double>(ids.size());
  state.counters["falsified"] = falsified;
}
BENCHMARK_CAPTURE(BM_FalsifyEveryClaim, thesis_4_4, "thesis-4.4")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_FalsifyEveryClaim, example1, "example1")->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1);

void BM_ClaimEvaluationDouble(benchmark::State& state) {
  const Claim claim = make_claim(ClaimId::prop2_everywhere, bundled("thesis-4.4"));
  std::vector<double> x{1.3, -0.4, 0.1, 0.05, 0.2, -0.3};
  for (auto _ : state) {
    x[0] += 1e-12;
    benchmark::DoNotOptimize(evaluate(claim, x));
  }
}
BENCHMARK(BM_ClaimEvaluationDouble);

void BM_ExactRecheck(benchmark::State& state, ClaimId id) {
  const ParameterSet ps = bundled("example1");
  const Claim claim = make_claim(id, ps);
  FalsifierOptions o;
  o.stop_at_first_counterexample = true;
  o.budget = 4000;
  const ClaimResult r = falsify(claim, o);
  for (auto _ : state) benchmark::DoNotOptimize(evaluate_exactly(claim, r.witness));
}
BENCHMARK_CAPTURE(BM_ExactRecheck, cor1_boundary_rational, ClaimId::cor1_boundary)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ExactRecheck, prop1_everywhere_algebraic, ClaimId::prop1_everywhere)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
