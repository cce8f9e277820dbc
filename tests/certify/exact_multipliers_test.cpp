// The exact-multiplier proof (certify/exact_multipliers.hpp): it proves the derivative step of Theorem 5
// where it holds — with no margin for the condition the proof needs — and refuses every claim that is
// false, also by a tiny amount, and every claim it does not fit.
#include "relsafe/certify/exact_multipliers.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <CGAL/Gmpq.h>

#include "certify_test_support.hpp"
#include "relsafe/testing/generators.hpp"
#include "relsafe/verify/exact_rational.hpp"
#include "relsafe/verify/falsifier.hpp"

namespace relsafe::certify {
namespace {

using namespace relsafe::certify::test_support;
using verify::exact_rational;

TEST(ExactMultipliers, ProveTheDecayConditionsDerivativeStepWithNoMargin) {
  const ParameterSet ps = bundled("thesis-remark3");
  const ProverResult r = prove_by_exact_multipliers(verify::make_claim(ClaimId::thm5_decay_decrease, ps));
  ASSERT_EQ(r.status, ProofStatus::proved) << r.stopped_by;
  ASSERT_TRUE(r.certified_margin.has_value());
  EXPECT_EQ(*r.certified_margin, 0.0);  // Hdot = -2 alpha H exactly at both robots' limits
  const ExactMultiplierCertificate c =
      exact_multiplier_certificate(verify::make_claim(ClaimId::thm5_decay_decrease, ps));
  ASSERT_EQ(c.multipliers.size(), 2u);
  EXPECT_EQ(c.multipliers[0].second, "2");
  EXPECT_EQ(c.multipliers[1].second, "2");
  EXPECT_EQ(c.remainder_max, "0");
  // The printed condition on the same set is false, and refused.
  const ProverResult printed = prove_by_exact_multipliers(verify::make_claim(ClaimId::thm5_decrease, ps));
  EXPECT_EQ(printed.status, ProofStatus::unknown);
  EXPECT_NE(printed.stopped_by.find("refused"), std::string::npos);
}

TEST(ExactMultipliers, PrintedConditionHasTheMarginFourGammaHMTimesAlphaMPlusMdot) {
  const ParameterSet ps = bundled("thesis-4.4");  // Mdot = 0
  const ProverResult r = prove_by_exact_multipliers(verify::make_claim(ClaimId::thm5_decrease, ps));
  ASSERT_EQ(r.status, ProofStatus::proved) << r.stopped_by;
  const double expected = 4.0 * ps.gamma_h * ps.iss_M * (ps.alpha * ps.iss_M + ps.iss_Mdot);
  ASSERT_TRUE(r.certified_margin.has_value());
  EXPECT_NEAR(*r.certified_margin, expected, 1e-14 * expected);
}

TEST(ExactMultipliers, RefuseClaimsTheyDoNotFit) {
  const ParameterSet ps = bundled("example1");
  for (ClaimId id : {ClaimId::cor1_everywhere,   // false on Example 1 (and input terms remain: e^T v)
                     ClaimId::prop1_everywhere,  // sqrt: not polynomial
                     ClaimId::lipschitz_linear,  // sqrt, no input
                     ClaimId::thm5_inclusion, ClaimId::cor1_boundary}) {
    const ProverResult r = prove_by_exact_multipliers(verify::make_claim(id, ps));
    EXPECT_EQ(r.status, ProofStatus::unknown) << verify::claim_name(id);
    EXPECT_NE(r.stopped_by.find("refused"), std::string::npos) << verify::claim_name(id) << ": " << r.stopped_by;
  }
}

RC_GTEST_PROP(ExactMultipliers, ProvedExactlyWhenTheBoundDecaysNoFasterThanAlphaM, ()) {
  // Perturbed instances around the tight case Mdot = -alpha M (relative offsets down to 1e-15): the printed
  // condition's derivative step is proved iff alpha M + Mdot >= 0 in exact arithmetic, and a claim the
  // falsifier breaks is never proved; the corrected condition's is proved for every Mdot, with no margin.
  ParameterSet ps = bundled("thesis-4.4");
  ps.alpha = *relsafe::testing::real_in(0.05, 3.0);
  ps.iss_M = *relsafe::testing::real_in(0.001, 0.5);
  ps.gamma_h = *relsafe::testing::real_in(0.5, 20.0);
  ps.w = {*relsafe::testing::real_in(0.05, 0.95), 0.0};
  ps.w[1] = 1.0 - ps.w[0];
  const double offset = *rc::gen::element(-1e-6, -1e-12, -1e-15, 0.0, 1e-15, 1e-12, 1e-6, 0.5, -0.5);
  ps.iss_Mdot = -ps.alpha * ps.iss_M * (1.0 + offset);
  const CGAL::Gmpq slack = exact_rational(ps.alpha) * exact_rational(ps.iss_M) + exact_rational(ps.iss_Mdot);
  const verify::Claim printed = verify::make_claim(ClaimId::thm5_decrease, ps);
  const ProverResult r = prove_by_exact_multipliers(printed);
  RC_ASSERT((r.status == ProofStatus::proved) == (slack >= 0));
  if (r.status == ProofStatus::proved) {
    RC_ASSERT(*r.certified_margin >= 0.0);
    verify::FalsifierOptions fo;
    fo.budget = 600;
    fo.seed = 3;
    RC_ASSERT(verify::falsify(printed, fo).verdict != verify::Verdict::falsified);
  }
  const ProverResult fixed = prove_by_exact_multipliers(verify::make_claim(ClaimId::thm5_decay_decrease, ps));
  RC_ASSERT(fixed.status == ProofStatus::proved);
}

}  // namespace
}  // namespace relsafe::certify
