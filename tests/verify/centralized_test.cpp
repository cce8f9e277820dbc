// centralized.boundary / centralized.everywhere (claim_functions.hpp, centralized_mirrored_halfplane): Theorem 4's
// condition (4.3) as a claim. Its admission hypothesis is the core's centralized_halfplane for the mirrored pair;
// at the true state (e = 0) it keeps C (Theorem 4), checked exactly at random instances; with an estimation error
// the witness search breaks both forms (Example 1's lesson: (4.3) needs the true state).
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "relsafe/testing/bundled.hpp"
#include "relsafe/verify/claims.hpp"
#include "relsafe/verify/exact.hpp"
#include "relsafe/verify/falsifier.hpp"
#include "relsafe/verify/testing/generators.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::verify;
namespace vt = relsafe::verify::testing;
using relsafe::testing::bundled;

TEST(CentralizedClaims, AdmissionIsTheCoreCentralizedConditionForTheMirroredPair) {
  const ParameterSet ps = bundled("thesis-4.4");
  const Claim c = make_claim(ClaimId::centralized_everywhere, ps);
  const std::vector<double> x{1.3, -0.4, 0.1, 0.05, 0.2, -0.3};
  const ClaimValues<double> v = evaluate(c, x);
  const Vec2 p_hat(1.3, -0.4), vel(0.2, -0.3);
  const HalfPlane4<double> hp = centralized_halfplane<double>(p_hat, Vec2(-p_hat), ps.R, ps.alpha);
  Eigen::Matrix<double, 4, 1> pair;
  pair << vel, -vel;  // v1 = v, v2 = -v
  EXPECT_DOUBLE_EQ(v.hypotheses[4].lhs, hp.a.dot(pair));
  EXPECT_EQ(v.hypotheses[4].rhs, hp.b);
  const Vec2 p = p_hat + Vec2(0.1, 0.05);
  const HalfPlane4<double> truth = centralized_halfplane<double>(p, Vec2(-p), ps.R, ps.alpha);
  EXPECT_DOUBLE_EQ(v.conclusion.lhs, truth.a.dot(pair));
  EXPECT_EQ(v.conclusion.rhs, truth.b);
}

void theorem4_at_the_truth(ClaimId id) {
  const ParameterSet ps = *vt::parameter_set();
  Claim claim = make_claim(id, ps);
  claim.constants.error_radius = 0.0;  // Theorem 4: the true relative state
  for (auto& var : claim.variables)
    if (var.name == "e.x" || var.name == "e.y") var.lo = var.hi = 0.0;
  const std::vector<double> x = *vt::claim_instance(claim);
  const ExactEvaluation ev = evaluate_exactly(claim, x);
  RC_PRE(ev.hypotheses_hold);
  RC_ASSERT(!ev.violated);
}

RC_GTEST_PROP(CentralizedClaims, Theorem4BoundaryHoldsAtTheTrueState, ()) {
  theorem4_at_the_truth(ClaimId::centralized_boundary);
}
RC_GTEST_PROP(CentralizedClaims, Theorem4EverywhereHoldsAtTheTrueState, ()) {
  theorem4_at_the_truth(ClaimId::centralized_everywhere);
}

TEST(CentralizedClaims, AnEstimationErrorBreaksBothForms) {
  const ParameterSet ps = bundled("thesis-4.4");
  for (ClaimId id : {ClaimId::centralized_boundary, ClaimId::centralized_everywhere}) {
    FalsifierOptions o;
    o.budget = 4000;
    o.seed = 7;
    const ClaimResult r = falsify(make_claim(id, ps), o);
    ASSERT_EQ(r.verdict, Verdict::falsified) << claim_name(id) << ": " << r.note;
    ASSERT_TRUE(r.exact.has_value());
    EXPECT_TRUE(r.exact->counterexample());
  }
}

}  // namespace
