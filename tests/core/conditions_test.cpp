// conditions.hpp: the barrier h (4.1) and its gradient, frame invariance of h, every condition family as a
// half-plane (Cor 1 (4.5), Prop 1, Prop 2, Thm 5 (4.12), Thm 6 (5.17), Thm 4 (4.3)), the thesis's reference
// numbers (Example 1 of §4.1 and the follow-up after Prop 2), and the implications the propositions claim.
#include "relsafe/core/conditions.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "relsafe/core/relative_dynamics.hpp"
#include "relsafe/testing/checkers.hpp"
#include "relsafe/testing/generators.hpp"

namespace {
using namespace relsafe;
using relsafe::testing::central_difference_jacobian;
using relsafe::testing::matrices_close;
using relsafe::testing::near_rel;
namespace gen = relsafe::testing;
using Params = ConditionParams<double>;

constexpr Family kDecentralized[] = {Family::cor1, Family::prop1, Family::prop2,
                                     Family::thm5, Family::thm6,  Family::thm5_decay};

// Example 1 (§4.1): R = 1/2, α(h) = 2h, w = 1/2; Prop 1/2 numbers use k_b = γ = 1.
Params example1() {
  Params c{};
  c.R = 0.5;
  c.alpha = 2.0;
  c.w = 0.5;
  c.gamma = 1.0;
  c.kb = 1.0;
  c.eta = 0.5;
  return c;
}

// A velocity in the k_b-ball admitted by `hp` (aᵀv ≤ b), built from a random ball point by moving it towards the
// ball's minimizer of aᵀv; `None` when no velocity of the ball is admitted. With probability 1/3 the result is on
// the constraint line (the tight case).
std::optional<Vec2> admitted_velocity_in_ball(const HalfPlane<double>& hp, double kb) {
  const Vec2 v0 = *gen::velocity_in_ball(kb);
  const double an = hp.a.norm();
  const Vec2 v_star = an > 0 ? Vec2(-kb * hp.a / an) : Vec2::Zero();
  const double g0 = -hp.slack(v0), g_star = -hp.slack(v_star);
  if (g_star > 0) return std::nullopt;
  if (g0 <= 0 && *gen::uniform_index(3) != 0) return v0;
  const double t_min = g0 <= 0 ? 0.0 : g0 / (g0 - g_star);
  const double t = *gen::uniform_index(3) == 0 ? t_min : t_min + (1.0 - t_min) * *gen::real_in(0.0, 1.0);
  return Vec2(v0 + t * (v_star - v0));
}

// ------------------------------------------------------------------ barrier h ------------------------------------

TEST(BarrierH, Values) {
  EXPECT_EQ(barrier_h<double>(Vec2(1.0, 0.0), 0.5), 0.0);  // on the boundary ‖p‖ = 2R
  EXPECT_EQ(barrier_h<double>(Vec2(2.0, 0.0), 0.5), 3.0);
  EXPECT_EQ(barrier_h<double>(Vec2(0.0, 0.0), 0.5), -1.0);
  EXPECT_EQ(barrier_h<double>(Vec2(3.0, 4.0), 1.0), 21.0);
}

RC_GTEST_PROP(BarrierH, GradientMatchesFiniteDifferences, ()) {
  const Vec2 p = *gen::position_in_disk(10.0);
  const double R = *gen::real_in(0.05, 2.0);
  const Eigen::MatrixXd fd = central_difference_jacobian(
      [&](const Vec2& q) { return Eigen::Matrix<double, 1, 1>(barrier_h<double>(q, R)); }, p, 1e-6);
  RELSAFE_RC_CHECK(matrices_close(Eigen::MatrixXd(J_barrier_h_p<double>(p).transpose()), fd, 1e-6));
}

// h is frame independent (§4.1, (4.9)): h(p_12^1) = h(p_12^g) = h(p_21^2).
RC_GTEST_PROP(BarrierH, IsFrameInvariant, ()) {
  const Pose2 a = *gen::pose(10.0), b = *gen::pose(10.0);
  const double R = *gen::real_in(0.05, 2.0);
  const Vec2 p12_1 = relative_state(a, b).head<2>();
  const Vec2 p21_2 = relative_state(b, a).head<2>();
  const Vec2 p12_g = b.p - a.p;
  const double h_world = barrier_h<double>(p12_g, R);
  RC_ASSERT(near_rel(barrier_h<double>(p12_1, R), h_world, 1e-12));
  RC_ASSERT(near_rel(barrier_h<double>(p21_2, R), h_world, 1e-12));
}

// ------------------------------------------------------------------ thesis reference numbers ---------------------

TEST(Example1, Cor1AtTheEstimateAdmitsForwardMotion) {
  const Params c = example1();
  const HalfPlane<double> hp = cor1_halfplane<double>(Vec2(2.0, 0.0), c);
  EXPECT_EQ(hp.a, Vec2(2.0, 0.0));
  EXPECT_DOUBLE_EQ(hp.b, 3.0);               // w α (‖p̂‖² − 4R²) = ½·2·(4 − 1)
  EXPECT_GE(hp.slack(Vec2(1.0, 0.0)), 0.0);  // 2·1 ≤ 3
  EXPECT_DOUBLE_EQ(hp.slack(Vec2(1.0, 0.0)), 1.0);
}

TEST(Example1, Cor1AtTheTruePositionRejectsForwardMotion) {
  const Params c = example1();
  const HalfPlane<double> hp = cor1_halfplane<double>(Vec2(1.0, 0.0), c);
  EXPECT_EQ(hp.b, 0.0);  // h(p) = 0: on the boundary
  EXPECT_LT(hp.slack(Vec2(1.0, 0.0)), 0.0);
  for (const double vx : {1e-9, 0.1, 1.0})
    for (const double vy : {-1.0, 0.0, 2.0}) EXPECT_LT(hp.slack(Vec2(vx, vy)), 0.0) << vx << ", " << vy;
}

RC_GTEST_PROP(Example1, Cor1AtTheTruePositionRejectsAnyPositiveFirstComponent, ()) {
  const double vx = *gen::real_in(1e-6, 5.0);
  const double vy = *gen::symmetric_real(5.0);
  RC_ASSERT(cor1_halfplane<double>(Vec2(1.0, 0.0), example1()).slack(Vec2(vx, vy)) < 0.0);
}

TEST(Example1, EvenTheCentralizedConditionIsViolatedAtTheTruth) {
  // (4.3) with both robots using the estimate [2, 0]: v_1 = v_2 = [1, 0] is admitted (4 ≤ α h = 6) ...
  const HalfPlane4<double> est = centralized_halfplane<double>(Vec2(2.0, 0.0), Vec2(2.0, 0.0), 0.5, 2.0);
  const Eigen::Vector4d v(1.0, 0.0, 1.0, 0.0);
  EXPECT_DOUBLE_EQ(est.b, 6.0);
  EXPECT_LE(est.a.dot(v), est.b);
  // ... but at the true relative position [1, 0] the bound is 0 and the same inputs violate it.
  const HalfPlane4<double> truth = centralized_halfplane<double>(Vec2(1.0, 0.0), Vec2(1.0, 0.0), 0.5, 2.0);
  EXPECT_EQ(truth.b, 0.0);
  EXPECT_GT(truth.a.dot(v), truth.b);
}

TEST(Example1, Proposition1GivesMinusOneHalf) {
  // [2 0] v ≤ −1, i.e. [1 0] v ≤ −1/2 (k_b = γ = 1)
  const HalfPlane<double> hp = prop1_halfplane<double>(Vec2(2.0, 0.0), example1());
  EXPECT_EQ(hp.a, Vec2(2.0, 0.0));
  EXPECT_DOUBLE_EQ(hp.b, -1.0);
  EXPECT_DOUBLE_EQ(hp.b / hp.a(0), -0.5);
  EXPECT_GE(hp.slack(Vec2(-0.5, 0.3)), 0.0);
  EXPECT_LT(hp.slack(Vec2(-0.49, 0.0)), 0.0);
}

TEST(Example1, Proposition2GivesMinusOne) {
  // [2 0] v ≤ −1 (same constraint as Prop 1 here)
  const HalfPlane<double> hp = prop2_halfplane<double>(Vec2(2.0, 0.0), example1());
  EXPECT_EQ(hp.a, Vec2(2.0, 0.0));
  EXPECT_DOUBLE_EQ(hp.b, -1.0);
}

TEST(Example1, FollowUpAfterProposition2) {
  // p̂ = [3, 0], k_b = 2, γ = 1, w α = 1 (α = 2, w = 1/2): Prop 1 gives [3 0] v ≤ 1, Prop 2 gives [3 0] v ≤ 3.
  Params c = example1();
  c.kb = 2.0;
  c.gamma = 1.0;
  const Vec2 p_hat(3.0, 0.0);
  const HalfPlane<double> h1 = prop1_halfplane<double>(p_hat, c);
  const HalfPlane<double> h2 = prop2_halfplane<double>(p_hat, c);
  EXPECT_EQ(h1.a, Vec2(3.0, 0.0));
  EXPECT_DOUBLE_EQ(h1.b, 1.0);
  EXPECT_EQ(h2.a, Vec2(3.0, 0.0));
  EXPECT_DOUBLE_EQ(h2.b, 3.0);
  // "Proposition 2 gives a larger admissible set" here
  EXPECT_LT(h1.slack(Vec2(0.5, 0.0)), 0.0);
  EXPECT_GE(h2.slack(Vec2(0.5, 0.0)), 0.0);
}

TEST(Thm5, HandComputedBound) {
  // thesis-4.4 numbers: R = 0.5, α = 0.5, w = 0.5, γ_h = 16, M = 0.1, at p̂ = [2, 0]:
  // b = wα h(p̂) − 2αγ_h M² − 2γ_h M Ṁ = 0.25·3 − 2·0.5·16·0.01 − 2·16·0.1·Ṁ.
  Params c{};
  c.R = 0.5;
  c.alpha = 0.5;
  c.w = 0.5;
  c.gamma_h = 16.0;
  c.M = 0.1;
  c.Mdot = 0.0;
  EXPECT_NEAR(thm5_halfplane<double>(Vec2(2.0, 0.0), c).b, 0.59, 1e-15);
  c.Mdot = -0.05;  // a shrinking error bound relaxes the constraint (Remark 3)
  EXPECT_NEAR(thm5_halfplane<double>(Vec2(2.0, 0.0), c).b, 0.75, 1e-15);
}

TEST(Thm6, HandComputedBound) {
  // R = 0.5, α = 0.5, w = 0.5, k_b = 0.7072, η = 0.5, E‖e‖ = 0.125, E‖e‖² = 0.02 at p̂ = [2, 0]:
  // E Γ_1 = 0.7072·0.125 + 0.25·(0.02 + 4·0.5·0.125) = 0.0884 + 0.0675 = 0.1559; b = 0.75 − (2/0.5)·0.1559 = 0.1264.
  Params c{};
  c.R = 0.5;
  c.alpha = 0.5;
  c.w = 0.5;
  c.kb = 0.7072;
  c.eta = 0.5;
  c.m1 = 0.125;
  c.m2 = 0.02;
  const HalfPlane<double> hp = thm6_halfplane<double>(Vec2(2.0, 0.0), c);
  EXPECT_EQ(hp.a, Vec2(2.0, 0.0));
  EXPECT_NEAR(hp.b, 0.1264, 1e-14);
}

// ------------------------------------------------------------------ properties of the families -------------------

RC_GTEST_PROP(Families, NormalIsTheEstimate, ()) {
  const Vec2 p_hat = *gen::position_in_disk(10.0);
  const Params c = *gen::condition_params();
  for (const Family f : kDecentralized) {
    RC_ASSERT(family_halfplane<double>(f, p_hat, c).a == p_hat);
  }
}

RC_GTEST_PROP(Families, DispatchCallsTheFamilyFunction, ()) {
  const Vec2 p_hat = *gen::position_in_disk(10.0);
  const Params c = *gen::condition_params();
  RC_ASSERT(family_halfplane<double>(Family::cor1, p_hat, c).b == cor1_halfplane<double>(p_hat, c).b);
  RC_ASSERT(family_halfplane<double>(Family::prop1, p_hat, c).b == prop1_halfplane<double>(p_hat, c).b);
  RC_ASSERT(family_halfplane<double>(Family::prop2, p_hat, c).b == prop2_halfplane<double>(p_hat, c).b);
  RC_ASSERT(family_halfplane<double>(Family::thm5, p_hat, c).b == thm5_halfplane<double>(p_hat, c).b);
  RC_ASSERT(family_halfplane<double>(Family::thm6, p_hat, c).b == thm6_halfplane<double>(p_hat, c).b);
  RC_ASSERT(family_halfplane<double>(Family::thm5_decay, p_hat, c).b == thm5_decay_halfplane<double>(p_hat, c).b);
}

RC_GTEST_PROP(Families, Thm5DecaySummedIsTheComparisonLemmasHypothesis, ()) {
  // Both robots at their thm5_decay limits (shares w, 1 − w): Ḣ = −2(b₁ + b₂) − 4γ_h M Ṁ is −2αH, for every
  // Ṁ; with the printed (4.12) the rate exceeds −2αH by 2γ_h·2M(αM + Ṁ), short of it when Ṁ < −αM.
  const Vec2 p_hat = *gen::position_in_disk(10.0);
  Params c = *gen::condition_params();
  c.Mdot = *gen::real_in(-3.0, 3.0) * c.alpha * c.M;
  Params c2 = c;
  c2.w = 1.0 - c.w;
  const double H = thm5_barrier_H<double>(p_hat, c);
  auto rate_at_limits = [&](Family f) {
    return -2.0 * (family_halfplane<double>(f, p_hat, c).b + family_halfplane<double>(f, Vec2(-p_hat), c2).b) -
           4.0 * c.gamma_h * c.M * c.Mdot;
  };
  const double scale = 1.0 + std::abs(c.alpha * barrier_h(p_hat, c.R)) + c.alpha * c.gamma_h * c.M * c.M +
                       c.gamma_h * c.M * std::abs(c.Mdot);
  RC_ASSERT(std::abs(rate_at_limits(Family::thm5_decay) + 2.0 * c.alpha * H) <= 1e-12 * scale);
  const double printed_excess = rate_at_limits(Family::thm5) + 2.0 * c.alpha * H;
  RC_ASSERT(std::abs(printed_excess - 4.0 * c.gamma_h * c.M * (c.alpha * c.M + c.Mdot)) <= 1e-12 * scale);
}

RC_GTEST_PROP(Families, NoneAdmitsEverything, ()) {
  const Vec2 p_hat = *gen::position_in_disk(10.0);
  const Vec2 v = *gen::position_in_disk(100.0);
  const HalfPlane<double> hp = family_halfplane<double>(Family::none, p_hat, *gen::condition_params());
  RC_ASSERT(hp.a == Vec2::Zero());
  RC_ASSERT(hp.slack(v) >= 0.0);
}

RC_GTEST_PROP(Families, PropositionsAreNeverLessRestrictiveThanCor1, ()) {
  const Vec2 p_hat = *gen::position_in_disk(10.0);
  Params c = *gen::condition_params();
  // γ, k_b ≥ 0 including 0 (where Prop 1 and Prop 2 reduce to Cor 1)
  c.gamma = *rc::gen::element(0.0, 1e-3, 0.3, 1.0, 3.0);
  c.kb = *rc::gen::element(0.0, 0.5, 2.0);
  const double b_cor1 = cor1_halfplane<double>(p_hat, c).b;
  const double b1 = prop1_halfplane<double>(p_hat, c).b;
  const double b2 = prop2_halfplane<double>(p_hat, c).b;
  if (c.gamma == 0.0) {  // equal, up to the rounding of sqrt(‖p̂‖²)² in Prop 1
    RC_ASSERT(near_rel(b1, b_cor1, 1e-14));
    RC_ASSERT(b2 == b_cor1);
  } else {
    RC_ASSERT(b1 <= b_cor1);
    RC_ASSERT(b2 <= b_cor1);
  }
}

RC_GTEST_PROP(Families, Thm6WithZeroMomentsIsCor1, ()) {
  const Vec2 p_hat = *gen::position_in_disk(10.0);
  Params c = *gen::condition_params();
  c.m1 = 0.0;
  c.m2 = 0.0;
  RC_ASSERT(thm6_halfplane<double>(p_hat, c).b == cor1_halfplane<double>(p_hat, c).b);
  // and any positive moment makes it strictly more restrictive
  c.m1 = *gen::real_in(1e-3, 0.5);
  c.m2 = c.m1 * c.m1;
  RC_ASSERT(thm6_halfplane<double>(p_hat, c).b < cor1_halfplane<double>(p_hat, c).b);
}

RC_GTEST_PROP(Families, Thm5WithZeroErrorBoundIsCor1, ()) {
  const Vec2 p_hat = *gen::position_in_disk(10.0);
  Params c = *gen::condition_params();
  c.M = 0.0;
  RC_ASSERT(thm5_halfplane<double>(p_hat, c).b == cor1_halfplane<double>(p_hat, c).b);
}

RC_GTEST_PROP(Families, Prop1BoundIsNondecreasingAlongARay, ()) {
  const Params c = *gen::condition_params();
  const double th = *gen::heading();
  const Vec2 dir(std::cos(th), std::sin(th));
  const double r1 = *gen::real_in(0.0, 10.0);
  const double r2 = r1 + *gen::real_in(0.0, 5.0);
  RC_ASSERT(prop1_halfplane<double>(r1 * dir, c).b <= prop1_halfplane<double>(r2 * dir, c).b);
  // flat (at wα(−4R²) − γk_b) inside the γ-disk, where max{‖p̂‖ − γ, 0} = 0
  if (r2 <= c.gamma) RC_ASSERT(prop1_halfplane<double>(r1 * dir, c).b == prop1_halfplane<double>(r2 * dir, c).b);
}

// Inside the error disk (‖p̂‖ ≤ γ) the true robot may be anywhere near the origin: max{‖p̂‖ − γ, 0} = 0 and the
// bound is the most conservative one, wα(−4R²) − γk_b, whatever ‖p̂‖.
RC_GTEST_PROP(Families, Prop1ClampsInsideTheErrorDisk, ()) {
  const Params c = *gen::condition_params();
  const Vec2 p_hat = *gen::position_in_disk(c.gamma);
  const double expected = c.w * c.alpha * (-4.0 * c.R * c.R) - c.gamma * c.kb;
  RC_ASSERT(near_rel(prop1_halfplane<double>(p_hat, c).b, expected, 1e-14));
}

// Proposition 2 (Nagumo form (4.19)): ‖e‖ ≤ γ, ‖v‖ ≤ k_b, v admitted at p̂, ‖p̂ + e‖ = 2R  ⇒  (p̂ + e)ᵀ v ≤ 0.
RC_GTEST_PROP(Families, Proposition2BoundaryImplication, ()) {
  Params c = *gen::condition_params();
  c.gamma = *gen::real_in(0.001, 1.0) * c.R;  // keep admissible inputs common; the claim is for any γ
  const double th = *gen::heading();
  const Vec2 p = 2.0 * c.R * Vec2(std::cos(th), std::sin(th));  // the true position, on the circle
  const Vec2 e = *gen::position_in_disk(c.gamma);
  const Vec2 p_hat = p - e;
  const auto v = admitted_velocity_in_ball(prop2_halfplane<double>(p_hat, c), c.kb);
  RC_PRE(v.has_value());
  RC_ASSERT(v->norm() <= c.kb * (1 + 1e-12));
  RC_ASSERT(std::abs((p_hat + e).norm() - 2.0 * c.R) < 1e-12);
  RC_ASSERT((p_hat + e).dot(*v) <= 1e-9);
}

// Proposition 1, everywhere form: v admitted at p̂, ‖e‖ ≤ γ, ‖v‖ ≤ k_b  ⇒  pᵀv ≤ wα(‖p‖² − 4R²) at p = p̂ + e.
RC_GTEST_PROP(Families, Proposition1EverywhereImplication, ()) {
  Params c = *gen::condition_params();
  // estimates inside the error disk, near the safety circle, and anywhere in the domain
  const double radius = *rc::gen::element(c.gamma, 2 * c.R + c.gamma, 6.0);
  const Vec2 p_hat = *gen::position_in_disk(radius);
  const Vec2 e = *gen::position_in_disk(c.gamma);
  const auto v = admitted_velocity_in_ball(prop1_halfplane<double>(p_hat, c), c.kb);
  RC_PRE(v.has_value());
  const Vec2 p = p_hat + e;
  const double rhs = c.w * c.alpha * barrier_h<double>(p, c.R);
  RC_ASSERT(p.dot(*v) <= rhs + 1e-9 * (1.0 + std::abs(rhs)));
  // which includes the Nagumo form on the boundary
}

// Corollary 1 sums to Theorem 4 (4.3) under perfect information (w_1 + w_2 = 1).
RC_GTEST_PROP(Families, Cor1PairImpliesCentralized, ()) {
  const Pose2 a = *gen::pose(5.0), b = *gen::pose(5.0);
  Params c1 = *gen::condition_params();
  Params c2 = c1;
  c2.w = 1.0 - c1.w;
  const Vec2 p12 = relative_state(a, b).head<2>(), p21 = relative_state(b, a).head<2>();
  const auto v1 = admitted_velocity_in_ball(cor1_halfplane<double>(p12, c1), 3.0);
  const auto v2 = admitted_velocity_in_ball(cor1_halfplane<double>(p21, c2), 3.0);
  RC_PRE(v1.has_value() && v2.has_value());
  const HalfPlane4<double> hp = centralized_halfplane<double>(p12, p21, c1.R, c1.alpha);
  const Eigen::Vector4d v(v1->x(), v1->y(), v2->x(), v2->y());
  RC_ASSERT(hp.a.dot(v) <= hp.b + 1e-9 * (1.0 + std::abs(hp.b)));
}

// The formulas are templated on the scalar: a wider type gives the same half-plane to double precision.
RC_GTEST_PROP(Families, ScalarTypeDoesNotChangeTheFormula, ()) {
  const Vec2 p_hat = *gen::position_in_disk(10.0);
  const Params c = *gen::condition_params();
  const ConditionParams<long double> cl = c.cast<long double>();
  const Vec2T<long double> pl = p_hat.cast<long double>();
  for (const Family f : kDecentralized) {
    const double bd = family_halfplane<double>(f, p_hat, c).b;
    const long double bl = family_halfplane<long double>(f, pl, cl).b;
    RC_ASSERT(near_rel(bd, static_cast<double>(bl), 1e-12));
  }
}

// ------------------------------------------------------------------ names ----------------------------------------

TEST(FamilyNames, RoundTrip) {
  for (const Family f : {Family::none, Family::centralized, Family::cor1, Family::prop1, Family::prop2, Family::thm5,
                         Family::thm6, Family::thm5_decay}) {
    const auto back = family_from_name(family_name(f));
    ASSERT_TRUE(back.has_value()) << family_name(f);
    EXPECT_EQ(*back, f);
  }
  EXPECT_EQ(family_name(Family::prop2), "prop2");
  EXPECT_EQ(family_name(Family::thm6), "thm6");
  EXPECT_FALSE(family_from_name("Cor1").has_value());
  EXPECT_FALSE(family_from_name("").has_value());
  EXPECT_FALSE(family_from_name("prop3").has_value());
  EXPECT_EQ(family_list(), "none, centralized, cor1, prop1, prop2, thm5, thm6, thm5_decay");
}

}  // namespace
