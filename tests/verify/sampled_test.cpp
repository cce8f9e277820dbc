// The `<family>.sampled` claims (claim_functions.hpp, evaluate_sampled_claim; docs/theory.md, "Safety
// between samples"): the margin in double agrees with the exact re-check at random instances, h along
// the held inputs is the quadratic of the share argument, a hold time past the closed form is falsified
// with a witness (τ, configuration) the exact re-check confirms, and Corollary 1 with an estimation
// error is unsafe between samples for a short hold too.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "relsafe/testing/bundled.hpp"
#include "relsafe/verify/claims.hpp"
#include "relsafe/verify/exact.hpp"
#include "relsafe/verify/exact_rational.hpp"
#include "relsafe/verify/falsifier.hpp"
#include "relsafe/verify/testing/generators.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::verify;
namespace vt = relsafe::verify::testing;
using relsafe::testing::bundled;

constexpr ClaimId kSampled[] = {ClaimId::cor1_sampled, ClaimId::prop1_sampled, ClaimId::prop2_sampled,
                                ClaimId::thm5_sampled, ClaimId::thm6_sampled};

TEST(SampledClaims, CoordinatesAreTheEverywhereFormAndTheTimeSinceTheSample) {
  ParameterSet ps = bundled("thesis-4.4");
  ps.Ts = 0.4;
  for (ClaimId id : kSampled) {
    const Claim c = make_claim(id, ps);
    SCOPED_TRACE(std::string(claim_name(id)));
    EXPECT_EQ(claim_form(id), ClaimForm::sampled);
    ASSERT_EQ(c.variables.size(), 7u);
    EXPECT_EQ(c.variables[6].name, "tau");
    EXPECT_EQ(c.variables[6].lo, 0.0);
    EXPECT_EQ(c.variables[6].hi, 0.4);
    EXPECT_NE(c.statement.find("hold"), std::string::npos);
  }
  EXPECT_EQ(claim_constants(ClaimId::thm5_sampled, ps, 1).error_radius, ps.iss_M);
  ps.gamma = {0.3, 0.2};
  EXPECT_EQ(claim_constants(ClaimId::prop2_sampled, ps, 1).error_radius, 0.2);  // the mirrored pair: both bounds
}

RC_GTEST_PROP(SampledClaims, DoubleMarginAgreesWithTheExactRecheck, ()) {
  ParameterSet ps = *vt::parameter_set();
  ps.Ts = *relsafe::testing::real_in(0.01, 5.0);
  const ClaimId id = kSampled[*relsafe::testing::uniform_index(5)];
  const Claim claim = make_claim(id, ps);
  const std::vector<double> x = *vt::claim_instance(claim);
  vt::rc_assert_double_agrees_with_exact(claim, x);
}

RC_GTEST_PROP(SampledClaims, HeldDistanceIsTheQuadraticOfTheShareArgument, ()) {
  // h(p(τ)) = h(p) + τḣ(0) + τ²‖v₂ − v₁‖², ḣ(0) = −2(pᵀv₁ + (−p)ᵀv₂), exactly in rationals.
  const Vec2 p = *relsafe::testing::position_in_disk(6.0);
  const Vec2 v1 = *relsafe::testing::position_in_disk(1.0), v2 = *relsafe::testing::position_in_disk(1.0);
  const double tau = *relsafe::testing::real_in(0.0, 3.0), R = 0.5;
  using Q = CGAL::Gmpq;
  const Vec2T<Q> pq(exact_rational(p(0)), exact_rational(p(1)));
  const Vec2T<Q> v1q(exact_rational(v1(0)), exact_rational(v1(1))), v2q(exact_rational(v2(0)), exact_rational(v2(1)));
  const Q tq = exact_rational(tau), Rq = exact_rational(R);
  const Q held = barrier_h(held_input_relative_position(pq, v1q, v2q, tq), Rq);
  const Q h_dot = Q(-2) * (dot(pq, v1q) + dot(Vec2T<Q>(-pq), v2q));
  const Vec2T<Q> dv = v2q - v1q;
  RC_ASSERT(held == barrier_h(pq, Rq) + tq * h_dot + tq * tq * squared_norm(dv));
}

void expect_witness(const Claim& claim, const ClaimResult& r) {
  ASSERT_EQ(r.verdict, Verdict::falsified) << claim_name(claim.id) << ": " << r.note;
  ASSERT_TRUE(r.exact.has_value());
  EXPECT_TRUE(r.exact->counterexample());
  // The witness is a configuration and a time: h(p(τ)) < 0 at some τ in [0, T_s], from a truth in C.
  const double tau = r.witness.at(6).approx;
  EXPECT_GE(tau, 0.0);
  EXPECT_LE(tau, claim.variables[6].hi);
  const ClaimValues<double> v = evaluate(claim, approximations(r.witness));
  EXPECT_LT(v.conclusion.rhs, 0.0);                                            // h at the held position
  EXPECT_GE(barrier_h(v.quantities[2], claim.constants.condition.R), -1e-12);  // h(p) at the sample
}

/// The witness search on `id` of thesis-4.4 with inputs held for Ts.
ClaimResult search_held(ClaimId id, double Ts) {
  ParameterSet ps = bundled("thesis-4.4");
  ps.Ts = Ts;
  FalsifierOptions o;
  o.budget = 6000;
  o.seed = 3;
  return falsify(make_claim(id, ps), o);
}

TEST(SampledClaims, FalsifierFindsAPlantedLongHold) {
  // Prop 2 is safe between samples for T_s <= 1/(2 alpha) = 1 s on thesis-4.4; a 40 s hold is not.
  ParameterSet ps = bundled("thesis-4.4");
  ps.Ts = 40.0;
  expect_witness(make_claim(ClaimId::prop2_sampled, ps), search_held(ClaimId::prop2_sampled, 40.0));
}

TEST(SampledClaims, Corollary1WithAnErrorFailsForAShortHold) {
  // At the boundary of C the error lets the admitted input point inward: unsafe for every T_s > 0.
  ParameterSet ps = bundled("thesis-4.4");
  ps.Ts = 0.05;
  expect_witness(make_claim(ClaimId::cor1_sampled, ps), search_held(ClaimId::cor1_sampled, 0.05));
}

TEST(SampledClaims, NoViolationFoundForAShortHoldOfProposition2) {
  EXPECT_EQ(search_held(ClaimId::prop2_sampled, 0.25).verdict, Verdict::no_violation_found);
}

}  // namespace
