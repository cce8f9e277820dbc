// The attained-margin proofs (certify/attained_margin.hpp): lipschitz.linear and prop1.everywhere are true
// with their margin attained; each step of the exact argument is checked, and planted false variants of
// the claims — also false by one unit in the last place — are refused, never proved.
#include "relsafe/certify/attained_margin.hpp"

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

const char* const kBundledSets[] = {"example1", "hexagon-6", "thesis-4.4", "thesis-5.2", "thesis-remark3"};

bool refused(const ProverResult& r) { return r.status == ProofStatus::unknown && r.stopped_by.find("refused") == 0; }

bool falsified(const Claim& claim) {
  verify::FalsifierOptions fo;
  fo.budget = 20000;
  fo.seed = 11;
  return verify::falsify(claim, fo).verdict == verify::Verdict::falsified;
}

TEST(AttainedMargin, LipschitzLinearProvedOnEveryBundledSetByTheDifferenceQuotient) {
  for (const char* name : kBundledSets) {
    const ParameterSet ps = bundled(name);
    const Claim claim = verify::make_claim(ClaimId::lipschitz_linear, ps);
    const CGAL::Gmpq g = exact_rational(ps.gamma_h), rho = exact_rational(ps.rho_max);
    const ProverResult r = prove_attained_margin(claim);
    ASSERT_EQ(r.status == ProofStatus::proved, g >= 0 && g * g >= 4 * rho * rho) << name << ": " << r.stopped_by;
    if (r.status != ProofStatus::proved) continue;
    EXPECT_EQ(*r.certified_margin, 0.0);
    const AttainedMarginCertificate c = attained_margin_certificate(claim);
    EXPECT_EQ(c.method, "difference quotient");
    // the multipliers 2 on both disc hypotheses: |p + q|^2 = 2|p|^2 + 2|q|^2 - |p - q|^2
    ASSERT_GE(c.steps.size(), 3u);
    EXPECT_NE(c.steps[2].find("2 x [|p|^2 <= rho_max^2 (p in D)] + 2 x [|q|^2 <= rho_max^2 (q in D)]"),
              std::string::npos)
        << c.steps[2];
    expect_dense_samples_agree(claim, 0.0, 50000);
  }
}

RC_GTEST_PROP(AttainedMargin, LipschitzProvedExactlyWhenGammaHIsAtLeastTwiceRhoMax, ()) {
  // gamma_h around the tight 2 rho_max, down to a relative 1e-16 below it: proved iff gamma_h >= 2 rho_max
  // in exact arithmetic; below, the claim is false (a pair near the rim breaks it), and never proved.
  ParameterSet ps = bundled("thesis-4.4");
  ps.rho_max = *relsafe::testing::real_in(0.5, 50.0);
  ps.R = *relsafe::testing::real_in(0.01, 0.2) * ps.rho_max;
  const double offset = *rc::gen::element(-0.5, -1e-6, -1e-12, -1e-16, 0.0, 1e-16, 1e-12, 1e-6);
  const Claim claim = planted(ClaimId::lipschitz_linear, ps, [&](ClaimConstants<double>& k) {
    k.rho_max = ps.rho_max;
    k.condition.R = ps.R;
    k.condition.gamma_h = 2.0 * ps.rho_max * (1.0 + offset);
  });
  const CGAL::Gmpq g = exact_rational(claim.constants.condition.gamma_h), rho = exact_rational(claim.constants.rho_max);
  const ProverResult r = prove_attained_margin(claim);
  RC_ASSERT((r.status == ProofStatus::proved) == (g * g >= 4 * rho * rho));
  if (r.status != ProofStatus::proved) RC_ASSERT(refused(r));
}

TEST(AttainedMargin, Prop1EverywhereProvedOnEveryBundledSetForEveryRobot) {
  for (const char* name : kBundledSets) {
    const ParameterSet ps = bundled(name);
    for (int robot : verify::distinct_robots(ps)) {
      const Claim claim = verify::make_claim(ClaimId::prop1_everywhere, ps, robot);
      const ProverResult r = prove_attained_margin(claim);
      ASSERT_EQ(r.status, ProofStatus::proved) << name << " robot " << robot << ": " << r.stopped_by;
      const AttainedMarginCertificate c = attained_margin_certificate(claim);
      EXPECT_EQ(c.method, "shrunk norm");
      // both branches of max(|p_hat| - gamma, 0): a quadratic below gamma, the reverse triangle above it
      std::string all;
      for (const auto& s : c.steps) all += s + "\n";
      EXPECT_NE(all.find("negative semidefinite"), std::string::npos) << all;
      EXPECT_NE(all.find("r n G = W"), std::string::npos) << all;
      expect_dense_samples_agree(claim, 0.0, 50000);
    }
  }
}

TEST(AttainedMargin, PlantedFalseProp1VariantsAreRefused) {
  // Each variant is false (the witness search breaks it): half the error in the condition, the gamma kb term
  // dropped, a doubled true error. None may be proved.
  const ParameterSet ps = bundled("thesis-4.4");
  const std::vector<std::function<void(ClaimConstants<double>&)>> plants = {
      [](ClaimConstants<double>& k) { k.condition.gamma = 0.5 * k.error_radius; },
      [](ClaimConstants<double>& k) { k.condition.kb = 0.0; },
      [](ClaimConstants<double>& k) { k.error_radius = 2.0 * k.condition.gamma; },
  };
  for (std::size_t i = 0; i < plants.size(); ++i) {
    const Claim claim = planted(ClaimId::prop1_everywhere, ps, plants[i]);
    EXPECT_TRUE(refused(prove_attained_margin(claim))) << "plant " << i;
    EXPECT_TRUE(falsified(claim)) << "plant " << i << " is not false: the test would not test anything";
  }
}

RC_GTEST_PROP(AttainedMargin, Prop1NeverProvedWhenTheConditionsErrorIsBelowTheTrueOne, ()) {
  // Random sets; the condition's gamma a relative offset below the true error radius (down to 1e-16) or equal.
  ParameterSet ps = bundled("thesis-4.4");
  ps.alpha = *relsafe::testing::real_in(0.05, 3.0);
  ps.kb = *relsafe::testing::real_in(0.05, 2.0);
  ps.R = *relsafe::testing::real_in(0.05, 1.0);
  const double gamma = *relsafe::testing::real_in(0.01, 1.0);
  ps.gamma = {gamma, gamma};
  ps.w = {*relsafe::testing::real_in(0.05, 0.95), 0.0};
  ps.w[1] = 1.0 - ps.w[0];
  const double offset = *rc::gen::element(-0.5, -1e-6, -1e-12, -1e-16, 0.0);
  const Claim claim = planted(ClaimId::prop1_everywhere, ps,
                              [&](ClaimConstants<double>& k) { k.condition.gamma = k.error_radius * (1.0 + offset); });
  const ProverResult r = prove_attained_margin(claim);
  const bool same = exact_rational(claim.constants.condition.gamma) == exact_rational(claim.constants.error_radius);
  RC_ASSERT((r.status == ProofStatus::proved) == same);
}

TEST(AttainedMargin, RefusesClaimsItDoesNotFit) {
  const ParameterSet ex1 = bundled("example1"), t44 = bundled("thesis-4.4");
  for (const auto& [id, ps] : std::vector<std::pair<ClaimId, ParameterSet>>{
           {ClaimId::cor1_everywhere, ex1},   // false on Example 1
           {ClaimId::prop2_everywhere, t44},  // true with a margin: the branch and bound's job
           {ClaimId::thm5_everywhere, t44},
           {ClaimId::lipschitz_squared, t44},  // false
           {ClaimId::prop1_boundary, t44},     // no method for the form
           {ClaimId::thm5_inclusion, t44}}) {
    const ProverResult r = prove_attained_margin(verify::make_claim(id, ps));
    EXPECT_TRUE(refused(r)) << verify::claim_name(id) << ": " << r.stopped_by;
  }
}

TEST(AttainedMargin, CertificateNamesTheMethod) {
  const Certificate c =
      certify_parameter_set(bundled("thesis-4.4"), "p", quick({"lipschitz.linear", "prop1.everywhere"}, 1));
  ASSERT_EQ(c.entries.size(), 2u);
  for (const auto& e : c.entries) {
    EXPECT_EQ(e.status, ProofStatus::proved) << e.id;
    EXPECT_NE(e.method.find("attained margin"), std::string::npos) << e.method;
    EXPECT_EQ(e.margin, 0.0);
    EXPECT_EQ(e.coverage, 1.0);
  }
}

}  // namespace
}  // namespace relsafe::certify
