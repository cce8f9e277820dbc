#include <relsafe/core/conditions.hpp>
#include <relsafe/core/safety_filter.hpp>
#include <relsafe/proofcheck/proof_check.hpp>
#include <relsafe/version.hpp>

#include <cstdio>
#include <fstream>

/// The installed proof checker on a proof file the installed `relsafe certify --proof` wrote: valid as written,
/// rejected at box 0 with that box removed.
int check_proof_file(const char* path) {
  std::ifstream in(path);
  const nlohmann::json proof = nlohmann::json::parse(in);
  const relsafe::proofcheck::ProofCheck ok = relsafe::proofcheck::check_proof(proof, path);
  nlohmann::json tampered = proof;
  tampered["boxes"].erase(tampered["boxes"].begin());
  const relsafe::proofcheck::ProofCheck bad = relsafe::proofcheck::check_proof(tampered, path);
  std::printf("proofcheck %s: %ld boxes %s; one removed: %s at box %ld\n", ok.claim.c_str(), ok.boxes,
              ok.verdict == relsafe::proofcheck::ProofVerdict::valid ? "valid" : "NOT valid",
              bad.verdict == relsafe::proofcheck::ProofVerdict::rejected ? "rejected" : "NOT rejected",
              bad.box.value_or(-1));
  return ok.verdict == relsafe::proofcheck::ProofVerdict::valid &&
                 bad.verdict == relsafe::proofcheck::ProofVerdict::rejected
             ? 0
             : 1;
}

int main(int argc, char** argv) {
  relsafe::FilterConfig cfg;
  cfg.family = relsafe::Family::prop2;
  cfg.params = {0.5, 0.5, 0.5, 0.3, 0.7072, 0.5, 0.1, 0.0, 16.0, 0.125, 0.02};
  const auto out = relsafe::filter_velocity(cfg, relsafe::Vec2(0.0, 0.5), relsafe::Vec2(0.0, 1.5), 1.5,
                                            relsafe::Mat2::Identity() * 0.01);
  std::printf("relsafe %s: v = [%g, %g], feasible %d\n", relsafe::kVersion, out.v.x(), out.v.y(), out.feasible);
  if (out.constraint_value > 1e-12) return 1;
  return argc > 1 ? check_proof_file(argv[1]) : 0;
}
