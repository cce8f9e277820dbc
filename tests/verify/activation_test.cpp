// activation.range (claim_functions.hpp, evaluate_activation_claim; docs/theory.md, "Activation range"): the
// margin in double agrees with the exact re-check at random instances, where none comes closer than the closed
// form r_act - eps - 2 s Ts, the falsifier breaks a planted activation range just above 2R with a witness the
// exact re-check confirms, and the worst range error is the noise's bound plus the tags' lever.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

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

RC_GTEST_PROP(ActivationClaim, DoubleMarginAgreesWithTheExactRecheckAndNoInstanceBeatsTheClosedForm, ()) {
  ParameterSet ps = *vt::parameter_set();
  ps.Ts = *relsafe::testing::real_in(0.01, 2.0);
  const Claim claim = make_claim(ClaimId::activation_range, ps);
  const std::vector<double> x = *vt::claim_instance(claim);
  const ClaimValues<double> v = vt::rc_assert_double_agrees_with_exact(claim, x);
  // ‖p(τ)‖ ≥ r_act − ε − 2sT_s: the closed form is a lower bound at every instance
  RC_ASSERT(v.quantities[2].norm() >= activation_closest_distance(claim.constants, ps.Ts) - 1e-9);
}

TEST(ActivationClaim, WorstRangeErrorIsTheNoiseBoundPlusTheTagsLever) {
  ParameterSet ps = bundled("thesis-4.4");
  ActivationRangeError e = activation_range_error(ps);
  EXPECT_EQ(e.noise, 0.5);
  EXPECT_EQ(e.lever, 0.0);  // (±0.2, 0) on both robots: the smallest range is at most |p|
  EXPECT_TRUE(e.bounded);
  ps.tags2.col(1) = Vec2(0.0, 0.3);  // no longer symmetric: the shortest arms 0.2 + 0.2
  e = activation_range_error(ps);
  EXPECT_DOUBLE_EQ(e.lever, 0.4);
  EXPECT_DOUBLE_EQ(e.total, 0.9);
  e = activation_range_error(bundled("thesis-5.2"));
  EXPECT_FALSE(e.bounded);
  EXPECT_DOUBLE_EQ(e.noise, 3.0 * 0.7071);
  EXPECT_DOUBLE_EQ(claim_constants(ClaimId::activation_range, ps, 1).speed_bound, largest_admissible_speed(ps));
  EXPECT_LE(largest_admissible_speed(ps), ps.kb);
  EXPECT_GE(largest_admissible_speed(ps), std::sqrt(0.5));
}

ClaimResult search(const ParameterSet& ps) {
  FalsifierOptions o;
  o.budget = 4000;
  o.seed = 5;
  return falsify(make_claim(ClaimId::activation_range, ps), o);
}

TEST(ActivationClaim, FalsifierBreaksAnActivationRangeJustAbove2R) {
  ParameterSet ps = bundled("thesis-4.4");
  ps.activation_range = 2.0 * ps.R + 0.01;  // below r* = 2R + eps + 2 s Ts = 1.854 m
  const ClaimResult r = search(ps);
  ASSERT_EQ(r.verdict, Verdict::falsified) << r.note;
  ASSERT_TRUE(r.exact.has_value());
  EXPECT_TRUE(r.exact->counterexample());
  const Claim claim = make_claim(ClaimId::activation_range, ps);
  const ClaimValues<double> v = evaluate(claim, approximations(r.witness));
  EXPECT_LT(v.quantities[2].norm(), 2.0 * ps.R);        // the held relative position inside the collision disc
  EXPECT_GE(v.hypotheses[0].rhs, ps.activation_range);  // from a sample where the filters were inactive
}

TEST(ActivationClaim, NoViolationFoundAboveTheClosedForm) {
  ParameterSet ps = bundled("thesis-4.4");
  const Claim claim = make_claim(ClaimId::activation_range, ps);
  ps.activation_range = smallest_safe_activation_range(claim.constants, ps.Ts) + 0.02;
  EXPECT_EQ(search(ps).verdict, Verdict::no_violation_found);
}

}  // namespace
