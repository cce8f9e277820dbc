// Certify benchmarks (docs/performance.md, "Certificate"):
//   - time to prove prop2.boundary on the §4.4 set with the interval prover (target ≤ 2 s);
//   - the whole certificate of the §4.4 set with the default options (target ≤ 30 s), 1 and 2 threads;
//   - one box decided in interval arithmetic.
#include <benchmark/benchmark.h>

#include <string>

#include "relsafe/testing/source_dir.hpp"
#include "relsafe/certify/certificate.hpp"
#include "relsafe/certify/prover.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::certify;

ParameterSet bundled(const std::string& name) {
  return load_parameter_set(relsafe::testing::source_dir() + "/examples/params/" + name + ".yaml");
}

void BM_ProveProp2Boundary_Thesis44(benchmark::State& state) {
  const verify::Claim claim = verify::make_claim(verify::ClaimId::prop2_boundary, bundled("thesis-4.4"));
  long boxes = 0;
  for (auto _ : state) {
    const ProverResult r = prove(claim);
    if (r.status != ProofStatus::proved) state.SkipWithError("not proved");
    boxes = r.boxes;
    benchmark::DoNotOptimize(r);
  }
  state.counters["boxes"] = static_cast<double>(boxes);
  state.counters["boxes_per_second"] =
      benchmark::Counter(static_cast<double>(boxes) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ProveProp2Boundary_Thesis44)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_WholeCertificate_Thesis44(benchmark::State& state) {
  const ParameterSet ps = bundled("thesis-4.4");
  CertifyOptions o;
  o.threads = static_cast<int>(state.range(0));
  int proved = 0;
  for (auto _ : state) {
    const Certificate c = certify_parameter_set(ps, "thesis-4.4.yaml", o);
    proved = c.count(ProofStatus::proved);
    benchmark::DoNotOptimize(c);
  }
  state.counters["proved"] = proved;
}
BENCHMARK(BM_WholeCertificate_Thesis44)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

void BM_EncloseOneBox_Prop2Everywhere(benchmark::State& state) {
  const verify::Claim claim = verify::make_claim(verify::ClaimId::prop2_everywhere, bundled("thesis-4.4"));
  const std::vector<double> lo = {1.0, 0.5, -0.1, -0.1, 0.1, -0.3}, hi = {1.1, 0.6, 0.0, 0.0, 0.2, -0.2};
  for (auto _ : state) benchmark::DoNotOptimize(enclose(claim, lo, hi));
}
BENCHMARK(BM_EncloseOneBox_Prop2Everywhere);

}  // namespace
