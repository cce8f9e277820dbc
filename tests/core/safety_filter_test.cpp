// safety_filter.hpp: the decentralized filter (family half-plane at p̂ + exact QP over U_ad, active only below the
// activation range), VelocityBox, and the Theorem 6 moments taken from the estimator covariance.
#include "relsafe/core/safety_filter.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "relsafe/testing/checkers.hpp"
#include "relsafe/testing/generators.hpp"

namespace {
using namespace relsafe;
using relsafe::testing::near_rel;
namespace gen = relsafe::testing;

rc::Gen<Family> any_decentralized_family() {
  return rc::gen::element(Family::cor1, Family::prop1, Family::prop2, Family::thm5, Family::thm6, Family::thm5_decay);
}

// Random SPD 2×2 covariance P = L Lᵀ + εI.
Mat2 random_covariance() {
  Mat2 L;
  L << *gen::real_in(0.0, 0.5), 0.0, *gen::symmetric_real(0.5), *gen::real_in(0.0, 0.5);
  return L * L.transpose() + 1e-6 * Mat2::Identity();
}

FilterConfig random_filter_config(Family f) {
  FilterConfig cfg;
  cfg.family = f;
  cfg.params = *gen::condition_params();
  cfg.box = *gen::velocity_box(1.0);
  cfg.activation_range = *gen::real_in(0.5, 4.0);
  cfg.moments_from_estimator = *rc::gen::arbitrary<bool>();
  return cfg;
}

TEST(VelocityBox, ClipAndContains) {
  const VelocityBox box{Vec2(-0.5, -0.2), Vec2(0.5, 0.3)};
  EXPECT_EQ(box.clip(Vec2(2.0, -1.0)), Vec2(0.5, -0.2));
  EXPECT_EQ(box.clip(Vec2(0.1, 0.1)), Vec2(0.1, 0.1));
  EXPECT_TRUE(box.contains(Vec2(0.5, 0.3)));  // closed box
  EXPECT_TRUE(box.contains(Vec2(-0.5, -0.2)));
  EXPECT_FALSE(box.contains(Vec2(0.5000001, 0.0)));
  EXPECT_FALSE(box.contains(Vec2(0.0, -0.21)));
}

TEST(ErrorMoments, FromCovarianceAreTraceAndItsRoot) {
  Mat2 P;
  P << 0.03, 0.01, 0.01, 0.06;
  const ErrorMoments m = moments_from_covariance(P);
  EXPECT_DOUBLE_EQ(m.m2, 0.09);
  EXPECT_DOUBLE_EQ(m.m1, 0.3);
  const ErrorMoments z = moments_from_covariance(Mat2::Zero());
  EXPECT_EQ(z.m1, 0.0);
  EXPECT_EQ(z.m2, 0.0);
  const ErrorMoments neg = moments_from_covariance(-Mat2::Identity());  // never a NaN from a bad covariance
  EXPECT_EQ(neg.m1, 0.0);
  EXPECT_EQ(neg.m2, 0.0);
}

RC_GTEST_PROP(ErrorMoments, TraceAndSqrtTraceWithJensen, ()) {
  const Mat2 P = random_covariance();
  const ErrorMoments m = moments_from_covariance(P);
  RC_ASSERT(m.m2 == P.trace());
  RC_ASSERT(near_rel(m.m1, std::sqrt(P.trace()), 1e-15));
  RC_ASSERT(m.m1 * m.m1 <= m.m2 * (1 + 1e-15));  // Jensen: (E‖e‖)² ≤ E‖e‖²
}

RC_GTEST_PROP(SafetyFilter, InactiveAboveTheActivationRangeClipsTheReference, ()) {
  const FilterConfig cfg = random_filter_config(*any_decentralized_family());
  const Vec2 v_ref = *gen::position_in_disk(3.0);
  const Vec2 p_hat = *gen::position_in_disk(5.0);
  const double range = cfg.activation_range + *gen::real_in(0.0, 5.0);  // includes range == activation_range
  const FilterOutput out = filter_velocity(cfg, v_ref, p_hat, range, random_covariance());
  RC_ASSERT(!out.active);
  RC_ASSERT(out.feasible);
  RC_ASSERT(out.v == cfg.box.clip(v_ref));
  RC_ASSERT(out.constraint_value == -out.constraint.slack(out.v));
}

RC_GTEST_PROP(SafetyFilter, ActiveBelowTheActivationRangeSolvesTheQp, ()) {
  const FilterConfig cfg = random_filter_config(*any_decentralized_family());
  const Vec2 v_ref = *gen::position_in_disk(3.0);
  const Vec2 p_hat = *gen::position_in_disk(5.0);
  const double range = cfg.activation_range * *gen::real_in(0.0, 1.0);
  const Mat2 P = random_covariance();
  const FilterOutput out = filter_velocity(cfg, v_ref, p_hat, range, P);
  RC_TAG(family_name(cfg.family), out.feasible ? "feasible" : "infeasible");
  RC_ASSERT(out.active);
  RC_ASSERT(out.v.allFinite());
  RC_ASSERT(cfg.box.contains(out.v));
  RC_ASSERT(out.constraint.a == p_hat);
  RC_ASSERT(std::abs(out.constraint_value - (p_hat.dot(out.v) - out.constraint.b)) < 1e-12);
  const QpResult<2> qp = solve_box_halfplane_qp<2>(v_ref, out.constraint.a, out.constraint.b, cfg.box.lo, cfg.box.hi);
  RC_ASSERT(out.v == qp.v);
  RC_ASSERT(out.feasible == qp.feasible);
  if (out.feasible) {
    RC_ASSERT(out.constraint_value <= 1e-9);
    // the filter is minimally invasive: when the clipped reference is admitted, it is returned unchanged
    if (out.constraint.slack(cfg.box.clip(v_ref)) >= 0) RC_ASSERT(out.v == cfg.box.clip(v_ref));
  } else {
    RC_ASSERT(out.constraint_value > 0.0);
  }
}

RC_GTEST_PROP(SafetyFilter, ConstraintIsTheFamilyHalfPlane, ()) {
  const Family f = *any_decentralized_family();
  const FilterConfig cfg = random_filter_config(f);
  const Vec2 p_hat = *gen::position_in_disk(5.0);
  const Mat2 P = random_covariance();
  const FilterOutput out = filter_velocity(cfg, Vec2::Zero(), p_hat, 0.0, P);
  ConditionParams<double> expected = cfg.params;
  if (f == Family::thm6 && cfg.moments_from_estimator) {
    expected.m1 = std::sqrt(P.trace());
    expected.m2 = P.trace();
  }
  const HalfPlane<double> hp = family_halfplane<double>(f, p_hat, expected);
  RC_ASSERT(out.constraint.a == hp.a);
  RC_ASSERT(near_rel(out.constraint.b, hp.b, 1e-14));
}

TEST(SafetyFilter, ActivationThresholdIsStrict) {
  // §4.4: the QP runs when the measured distance is *below* the threshold (2 m in the thesis).
  FilterConfig cfg;  // cor1, activation_range = 2
  cfg.params = ConditionParams<double>{0.5, 2.0, 0.5, 1.0, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0};
  const Vec2 p_hat(1.0, 0.0);  // on the boundary: b = 0, v_ref = [1, 0] is not admitted
  EXPECT_FALSE(filter_velocity(cfg, Vec2(1.0, 0.0), p_hat, 2.0, Mat2::Zero()).active);
  EXPECT_EQ(filter_velocity(cfg, Vec2(1.0, 0.0), p_hat, 2.0, Mat2::Zero()).v, Vec2(0.5, 0.0));  // clipped only
  const FilterOutput below = filter_velocity(cfg, Vec2(1.0, 0.0), p_hat, std::nextafter(2.0, 0.0), Mat2::Zero());
  EXPECT_TRUE(below.active);
  EXPECT_NEAR(below.v(0), 0.0, 1e-15);
}

TEST(SafetyFilter, Thm6UsesCovarianceMomentsOnlyWhenAskedTo) {
  FilterConfig cfg;
  cfg.family = Family::thm6;
  cfg.params = ConditionParams<double>{0.5, 0.5, 0.5, 0.3, 0.7072, 0.5, 0.1, 0.0, 16.0, 0.125, 0.02};
  const Vec2 p_hat(2.0, 0.0);
  Mat2 P;
  P << 0.01, 0.0, 0.0, 0.03;  // tr = 0.04: E‖e‖² = 0.04, E‖e‖ = 0.2
  // b = wα h − (2/η)(k_b m1 + wα(m2 + 4R m1)) = 0.75 − 4(0.7072·0.2 + 0.25(0.04 + 0.4)) = 0.75 − 4·0.25144 = −0.25576
  cfg.moments_from_estimator = true;
  EXPECT_NEAR(filter_velocity(cfg, Vec2::Zero(), p_hat, 0.0, P).constraint.b, -0.25576, 1e-14);
  // from params (m1 = 0.125, m2 = 0.02): b = 0.1264 (see conditions_test Thm6.HandComputedBound)
  cfg.moments_from_estimator = false;
  EXPECT_NEAR(filter_velocity(cfg, Vec2::Zero(), p_hat, 0.0, P).constraint.b, 0.1264, 1e-14);
  // other families ignore the covariance
  cfg.family = Family::cor1;
  cfg.moments_from_estimator = true;
  EXPECT_DOUBLE_EQ(filter_velocity(cfg, Vec2::Zero(), p_hat, 0.0, P).constraint.b, 0.75);
}

TEST(SafetyFilter, Example1WithProposition2PushesBack) {
  // Example 1 at the estimate p̂ = [2, 0] with k_b = γ = 1: Prop 2 gives 2 v_x ≤ −1; v_ref = [1, 0] in the box
  // [−1, 1]² is projected to [−1/2, 0].
  FilterConfig cfg;
  cfg.family = Family::prop2;
  cfg.params = ConditionParams<double>{0.5, 2.0, 0.5, 1.0, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0};
  cfg.box = VelocityBox{Vec2(-1, -1), Vec2(1, 1)};
  const FilterOutput out = filter_velocity(cfg, Vec2(1.0, 0.0), Vec2(2.0, 0.0), 1.5, Mat2::Zero());
  EXPECT_TRUE(out.active);
  EXPECT_TRUE(out.feasible);
  EXPECT_NEAR(out.v(0), -0.5, 1e-15);
  EXPECT_NEAR(out.v(1), 0.0, 1e-15);
  EXPECT_NEAR(out.constraint_value, 0.0, 1e-15);
  // Cor 1 at the same estimate admits the reference: unchanged
  cfg.family = Family::cor1;
  const FilterOutput c1 = filter_velocity(cfg, Vec2(1.0, 0.0), Vec2(2.0, 0.0), 1.5, Mat2::Zero());
  EXPECT_TRUE(c1.active);
  EXPECT_EQ(c1.v, Vec2(1.0, 0.0));
  EXPECT_DOUBLE_EQ(c1.constraint_value, 2.0 - 3.0);
}

TEST(SafetyFilter, InfeasibleReportsAndStaysInTheBox) {
  // Prop 2 at p̂ = [2, 0] demands v_x ≤ −1/2; a box with v_x ≥ −0.2 cannot: least violation at v_x = −0.2.
  FilterConfig cfg;
  cfg.family = Family::prop2;
  cfg.params = ConditionParams<double>{0.5, 2.0, 0.5, 1.0, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0};
  cfg.box = VelocityBox{Vec2(-0.2, -1), Vec2(1, 1)};
  const FilterOutput out = filter_velocity(cfg, Vec2(1.0, 0.3), Vec2(2.0, 0.0), 1.0, Mat2::Zero());
  EXPECT_TRUE(out.active);
  EXPECT_FALSE(out.feasible);
  EXPECT_EQ(out.v, Vec2(-0.2, 0.3));
  EXPECT_NEAR(out.constraint_value, 2 * -0.2 + 1.0, 1e-15);
  EXPECT_GT(out.constraint_value, 0.0);
}

RC_GTEST_PROP(SafetyFilter, NoneAndCentralizedNeverFilter, ()) {
  const Family f = *rc::gen::element(Family::none, Family::centralized);
  const FilterConfig cfg = random_filter_config(f);
  const Vec2 v_ref = *gen::position_in_disk(3.0);
  const FilterOutput out = filter_velocity(cfg, v_ref, *gen::position_in_disk(5.0), 0.0, random_covariance());
  RC_ASSERT(!out.active);
  RC_ASSERT(out.feasible);
  RC_ASSERT(out.v == cfg.box.clip(v_ref));
}

}  // namespace
