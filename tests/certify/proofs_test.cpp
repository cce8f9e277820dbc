// The heavier proofs of the certify layer (label `proof`: run by the ci preset, the certify library under
// the sanitizers like every library): certified margins, the thesis's propositions proved by duality and checked by
// dense sampling, planted false claims never proved with a budget that proves the true ones, and the
// certificate's verdicts on the thesis set for 1 and 2 threads.
#include <gtest/gtest.h>

#include "certify_test_support.hpp"

#include <cmath>
#include <functional>
#include <string>

#include "relsafe/certify/certificate.hpp"
#include "relsafe/certify/lagrangian.hpp"
#include "relsafe/certify/prover.hpp"

namespace relsafe::certify {
namespace {

using verify::Claim;
using verify::ClaimConstants;
using verify::ClaimId;

using namespace relsafe::certify::test_support;

const CertificateEntry& entry(const Certificate& c, const std::string& id) {
  for (const auto& e : c.entries)
    if (e.id == id) return e;
  throw std::runtime_error("no entry " + id);
}

TEST(Prover, CertifiesAMarginBelowTheObservedOne) {
  // The falsifier's best on thesis-4.4 is a violation of -0.0876 (docs/claims.md): the margin is at most
  // 0.0876. A certified margin of 0.03 is provable, one of 0.1 is not.
  const Claim claim = verify::make_claim(ClaimId::prop2_boundary, bundled("thesis-4.4"));
  ProverOptions opt;
  opt.required_margin = 0.03;
  opt.max_boxes = 16'000'000;
  const ProverResult r = prove(claim, opt);
  ASSERT_EQ(r.status, ProofStatus::proved) << r.stopped_by << " after " << r.boxes << " boxes, coverage " << r.coverage;
  EXPECT_GE(*r.certified_margin, 0.03);
  expect_dense_samples_agree(claim, 0.03);
  // Four times the boxes that proved 0.03: a prover that accepted an unattainable margin would have done so
  // within them (a pass that ends on the budget or on "margin not met" sets no margin).
  opt.required_margin = 0.1;
  opt.max_boxes = 4 * r.boxes;
  const ProverResult too_much = prove(claim, opt);
  EXPECT_NE(too_much.status, ProofStatus::proved);
  EXPECT_FALSE(too_much.certified_margin.has_value());
}

TEST(Prover, PlantedFalseClaimsAreNeverProved) {
  for (const char* set : {"example1", "thesis-4.4"}) {
    SCOPED_TRACE(set);
    const ParameterSet ps = bundled(set);
    ProverOptions opt;
    opt.max_boxes = 200000;
    const std::vector<std::pair<ClaimId, std::function<void(ClaimConstants<double>&)>>> planted_claims = {
        {ClaimId::prop2_boundary, [](ClaimConstants<double>& k) { k.condition.kb = 0.0; }},  // γk_b dropped
        {ClaimId::prop1_boundary, [](ClaimConstants<double>& k) { k.condition.kb = 0.0; }},
        {ClaimId::prop2_boundary, [](ClaimConstants<double>& k) { k.condition.gamma = -k.condition.gamma; }},  // sign
        {ClaimId::prop2_boundary, [](ClaimConstants<double>& k) { k.condition.gamma *= 0.5; }},  // margin shrunk
        {ClaimId::prop2_everywhere, [](ClaimConstants<double>& k) { k.condition.gamma *= 0.5; }},
        {ClaimId::thm5_boundary, [](ClaimConstants<double>& k) { k.condition.M = 0.0; }},  // no ISS margin
    };
    for (const auto& [id, mutate] : planted_claims) {
      const ProverResult r = prove(planted(id, ps, mutate), opt);
      SCOPED_TRACE(std::string(verify::claim_name(id)));
      EXPECT_NE(r.status, ProofStatus::proved);
      if (r.status == ProofStatus::falsified) {
        ASSERT_TRUE(r.exact.has_value());
        EXPECT_TRUE(r.exact->counterexample());
      }
    }
  }
}

TEST(Duality, ProvesTheThesisPropositionsWithAMargin) {
  ParameterSet ps = bundled("thesis-4.4");
  ps.rho_max = 3.0;  // a smaller domain keeps the test fast; the certificate runs on the file's 8 m
  for (ClaimId id : {ClaimId::prop2_boundary, ClaimId::prop2_everywhere, ClaimId::prop1_boundary,
                     ClaimId::thm5_boundary, ClaimId::thm6_boundary, ClaimId::thm6_everywhere}) {
    const verify::Claim claim = verify::make_claim(id, ps);
    SCOPED_TRACE(std::string(verify::claim_name(id)));
    const ProverResult r = prove_by_duality(claim);
    ASSERT_EQ(r.status, ProofStatus::proved) << r.stopped_by << ", coverage " << r.coverage;
    ASSERT_TRUE(r.certified_margin.has_value());
    EXPECT_GE(*r.certified_margin, 0.0);
    // dense samples of the full claim (v included) agree with the certified margin
    expect_dense_samples_agree(claim, *r.certified_margin, 100000);
  }
}

TEST(Duality, PlantedFalseClaimsAreNeverProved) {
  for (const char* set : {"example1", "thesis-4.4"}) {
    SCOPED_TRACE(set);
    ParameterSet ps = bundled(set);
    ps.rho_max = 3.0;
    const std::vector<std::pair<ClaimId, std::function<void(ClaimConstants<double>&)>>> planted = {
        {ClaimId::prop2_boundary, [](ClaimConstants<double>& k) { k.condition.kb = 0.0; }},
        {ClaimId::prop2_everywhere, [](ClaimConstants<double>& k) { k.condition.kb = 0.0; }},
        {ClaimId::prop1_boundary, [](ClaimConstants<double>& k) { k.condition.kb = 0.0; }},
        {ClaimId::prop2_boundary, [](ClaimConstants<double>& k) { k.condition.gamma = -k.condition.gamma; }},
        {ClaimId::prop2_everywhere, [](ClaimConstants<double>& k) { k.condition.gamma *= 0.5; }},
        {ClaimId::thm5_boundary, [](ClaimConstants<double>& k) { k.condition.M = 0.0; }},
        {ClaimId::cor1_boundary, [](ClaimConstants<double>&) {}},  // Corollary 1 itself is false here
        {ClaimId::cor1_everywhere, [](ClaimConstants<double>&) {}},
    };
    ProverOptions opt;
    opt.max_boxes = 40000;
    for (const auto& [id, mutate] : planted) {
      verify::Claim claim = verify::make_claim(id, ps);
      mutate(claim.constants);
      SCOPED_TRACE(std::string(verify::claim_name(id)));
      EXPECT_NE(prove_by_duality(claim, opt).status, ProofStatus::proved);
    }
  }
}

TEST(Certificate, VerdictsOnTheThesisSet) {
  const std::vector<std::string> ids = {"cor1.boundary",      "thm6.boundary",      "thm6.markov",
                                        "assumption.kb_ball", "assumption.weights", "qp.feasible.cor1",
                                        "qp.feasible.thm6"};
  const Certificate c = certify_parameter_set(bundled("thesis-4.4"), "thesis-4.4.yaml", quick(ids, 2));
  ASSERT_EQ(c.entries.size(), ids.size());
  EXPECT_EQ(entry(c, "cor1.boundary").status, ProofStatus::falsified);  // the thesis's Example 1 point
  ASSERT_TRUE(entry(c, "cor1.boundary").exact.has_value());
  EXPECT_TRUE(entry(c, "cor1.boundary").exact->counterexample());
  EXPECT_EQ(entry(c, "thm6.boundary").status, ProofStatus::proved);
  EXPECT_GE(*entry(c, "thm6.boundary").margin, 0.0);
  EXPECT_EQ(entry(c, "thm6.markov").status, ProofStatus::proved);
  EXPECT_NE(entry(c, "thm6.markov").method.find("analytic"), std::string::npos);  // says how it was proved
  EXPECT_EQ(entry(c, "assumption.kb_ball").status, ProofStatus::proved);
  EXPECT_EQ(entry(c, "assumption.weights").status, ProofStatus::proved);
  EXPECT_EQ(entry(c, "qp.feasible.cor1").status, ProofStatus::proved);
  // The PrCBF's moment term makes its QP infeasible beyond 2R (docs/certify.md).
  EXPECT_EQ(entry(c, "qp.feasible.thm6").status, ProofStatus::falsified);
  EXPECT_EQ(c.exit_status(), 1);
}

TEST(Certificate, SameVerdictsWhateverTheThreadCount) {
  const std::vector<std::string> ids = {"prop2.boundary", "prop1.everywhere", "thm5.inclusion", "qp.feasible.prop2"};
  const Certificate one = certify_parameter_set(bundled("thesis-4.4"), "p", quick(ids, 1));
  const Certificate two = certify_parameter_set(bundled("thesis-4.4"), "p", quick(ids, 2));
  ASSERT_EQ(one.entries.size(), two.entries.size());
  for (std::size_t i = 0; i < one.entries.size(); ++i) {
    EXPECT_EQ(one.entries[i].id, two.entries[i].id);
    EXPECT_EQ(one.entries[i].status, two.entries[i].status) << one.entries[i].id;
    EXPECT_EQ(one.entries[i].boxes, two.entries[i].boxes) << one.entries[i].id;
    EXPECT_EQ(one.entries[i].coverage, two.entries[i].coverage) << one.entries[i].id;
    EXPECT_EQ(one.entries[i].margin, two.entries[i].margin) << one.entries[i].id;
  }
}

}  // namespace
}  // namespace relsafe::certify
