// se2.hpp: rotation, wrap_angle, pose_rate and the exact SE(2) integration of (3.1)-(3.3);
// relative_state (3.7 frames) checked end to end against ranges computed from world tag positions.
#include "relsafe/core/se2.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "relsafe/core/random.hpp"
#include "relsafe/core/range_model.hpp"
#include "relsafe/core/relative_dynamics.hpp"
#include "relsafe/testing/checkers.hpp"
#include "relsafe/testing/generators.hpp"

namespace {
using namespace relsafe;
using relsafe::testing::matrices_close;
using relsafe::testing::near_rel;
namespace gen = relsafe::testing;
using relsafe::testing::kPi;

// Reference integrator for (3.1): classical RK4 on [p; ψ] with ṗ = R(ψ) v, ψ̇ = ω.
Pose2 rk4_integrate(const Pose2& x0, const Twist2& u, double dt, int steps) {
  Eigen::Vector3d x(x0.p(0), x0.p(1), x0.psi);
  auto f = [&](const Eigen::Vector3d& s) {
    const double c = std::cos(s(2)), sn = std::sin(s(2));
    return Eigen::Vector3d(c * u.v(0) - sn * u.v(1), sn * u.v(0) + c * u.v(1), u.omega);
  };
  const double h = dt / steps;
  for (int k = 0; k < steps; ++k) {
    const Eigen::Vector3d k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return Pose2{x.head<2>(), x(2)};
}

// Angular distance on the circle, in [0, π].
double angle_distance(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * kPi)); }

TEST(Rotation, IsTheCounterClockwiseRotationMatrix) {
  const Mat2 R = rotation(kPi / 2);
  EXPECT_NEAR(R(0, 0), 0.0, 1e-15);
  EXPECT_NEAR(R(0, 1), -1.0, 1e-15);
  EXPECT_NEAR(R(1, 0), 1.0, 1e-15);
  EXPECT_NEAR(R(1, 1), 0.0, 1e-15);
  // a body-frame x axis maps to the fixed-frame y axis when ψ = π/2
  EXPECT_TRUE(matrices_close(R * Vec2(1, 0), Vec2(0, 1), 1e-15));
}

RC_GTEST_PROP(Rotation, IsOrthonormalAndAdditive, ()) {
  const double a = *gen::heading(), b = *gen::heading();
  const Mat2 Ra = rotation(a);
  RC_ASSERT((Ra.transpose() * Ra - Mat2::Identity()).cwiseAbs().maxCoeff() < 1e-14);
  RC_ASSERT(std::abs(Ra.determinant() - 1.0) < 1e-14);
  RC_ASSERT((Ra * rotation(b) - rotation(a + b)).cwiseAbs().maxCoeff() < 1e-14);
}

RC_GTEST_PROP(Rotation, DerivativeIsRTimesUnitSkew, ()) {
  const double a = *gen::heading();
  const double h = 1e-6;
  const Mat2 fd = (rotation(a + h) - rotation(a - h)) / (2 * h);
  RELSAFE_RC_CHECK(matrices_close(fd, Mat2(rotation(a) * unit_skew()), 1e-8));
}

// The memo returns rotation(ψ) bit for bit: recomputed when the angle changes (−0 and +0 included, whose
// sines differ in sign), reused while it does not.
TEST(RotationMemo, IsTheRotationOfTheAngleBitForBit) {
  RotationMemo memo;
  Rng rng(7);
  double psi = 0.3;
  for (int k = 0; k < 200; ++k) {
    if (k % 3 == 0) psi = rng.uniform(-kPi, kPi);  // a new angle every third call, the same one between
    const Mat2 expected = rotation(psi);
    EXPECT_EQ(memo(psi), expected) << k;
  }
  EXPECT_FALSE(std::signbit(memo(0.0)(1, 0)));
  EXPECT_TRUE(std::signbit(memo(-0.0)(1, 0)));  // sin(−0) = −0: a new entry, not the +0 one
  EXPECT_FALSE(std::signbit(memo(0.0)(1, 0)));
}

TEST(WrapAngle, NamedValues) {
  EXPECT_EQ(wrap_angle(0.0), 0.0);
  EXPECT_EQ(wrap_angle(kPi), kPi);   // π is inside (−π, π]
  EXPECT_EQ(wrap_angle(-kPi), kPi);  // −π is not; it maps to π
  EXPECT_NEAR(wrap_angle(kPi / 2 + 2 * kPi), kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-kPi / 2 - 4 * kPi), -kPi / 2, 1e-14);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-3 * kPi / 2), kPi / 2, 1e-15);
  EXPECT_GT(wrap_angle(std::nextafter(-kPi, 0.0)), -kPi);
  EXPECT_LE(wrap_angle(std::nextafter(kPi, 4.0)), kPi);
}

RC_GTEST_PROP(WrapAngle, RangeAndSameDirection, ()) {
  const double a = *gen::symmetric_real(1000.0);
  const double w = wrap_angle(a);
  RC_ASSERT(w > -kPi);
  RC_ASSERT(w <= kPi);
  RC_ASSERT(angle_distance(w, a) < 1e-12);
  // idempotent on its range
  RC_ASSERT(wrap_angle(w) == w || angle_distance(wrap_angle(w), w) < 1e-15);
}

// wrap_angle's form through std::fmod for every argument: the one-subtraction branch must keep its bits.
double wrap_angle_by_fmod(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

TEST(WrapAngle, SameBitsAsTheFmodFormAtTheBranchEdges) {
  const double two_pi = 2.0 * kPi;
  for (const double b : {-two_pi, 0.0, -0.0, two_pi, 2.0 * two_pi}) {
    double a = std::nextafter(std::nextafter(b - kPi, -1e9), -1e9);  // two ulps below the edge, up to two above
    for (int k = 0; k < 5; ++k, a = std::nextafter(a, 1e9)) {
      const double w = wrap_angle(a), ref = wrap_angle_by_fmod(a);
      EXPECT_EQ(std::signbit(w), std::signbit(ref)) << a;
      EXPECT_EQ(w, ref) << a;
    }
  }
  EXPECT_TRUE(std::isnan(wrap_angle(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(wrap_angle(std::numeric_limits<double>::infinity())));
}

RC_GTEST_PROP(WrapAngle, SameBitsAsTheFmodForm, ()) {
  const double scale = *rc::gen::element(1e-12, 1.0, 3.0, 3.0 * kPi, 10.0, 1e6);
  const double a = *gen::symmetric_real(scale);
  const double w = wrap_angle(a), ref = wrap_angle_by_fmod(a);
  RC_ASSERT(std::signbit(w) == std::signbit(ref));
  RC_ASSERT(w == ref);
}

RC_GTEST_PROP(PoseRate, IsGTimesU, ()) {
  const Pose2 x = *gen::pose(5.0);
  const Twist2 u = *gen::twist(1.0, 1.0);
  const Vec3 r = pose_rate(x, u);
  RC_ASSERT(std::abs(r(0) - (std::cos(x.psi) * u.v(0) - std::sin(x.psi) * u.v(1))) < 1e-15);
  RC_ASSERT(std::abs(r(1) - (std::sin(x.psi) * u.v(0) + std::cos(x.psi) * u.v(1))) < 1e-15);
  RC_ASSERT(r(2) == u.omega);
}

RC_GTEST_PROP(IntegratePose, ZeroOmegaIsStraightLine, ()) {
  const Pose2 x = *gen::pose(5.0);
  const Vec2 v(*gen::symmetric_real(1.0), *gen::symmetric_real(1.0));
  const double dt = *gen::real_in(0.0, 3.0);
  const Pose2 y = integrate_pose(x, Twist2{v, 0.0}, dt);
  const Vec2 expected = x.p + rotation(x.psi) * v * dt;
  RC_ASSERT((y.p - expected).cwiseAbs().maxCoeff() < 1e-14);
  RC_ASSERT(angle_distance(y.psi, x.psi) < 1e-15);
}

RC_GTEST_PROP(IntegratePose, MatchesRk4OfTheKinematics, ()) {
  const Pose2 x = *gen::pose(5.0);
  const Twist2 u = *gen::twist(1.0, 2.0);
  const double dt = *gen::real_in(0.01, 2.0);
  const Pose2 y = integrate_pose(x, u, dt);
  const Pose2 ref = rk4_integrate(x, u, dt, 500);
  RC_LOG() << "dt = " << dt << ", omega dt = " << u.omega * dt;
  RC_ASSERT((y.p - ref.p).cwiseAbs().maxCoeff() < 1e-9);
  RC_ASSERT(angle_distance(y.psi, ref.psi) < 1e-12);
  RC_ASSERT(y.psi > -kPi);
  RC_ASSERT(y.psi <= kPi);
}

// The series branch (|ω dt| < 1e-6) and the closed form must agree with the true flow on both sides of the switch,
// to double precision (a (1 − cos θ)/θ written as such loses ~10 digits just above the switch).
TEST(IntegratePose, SmallRotationSeriesBranch) {
  const Pose2 x{Vec2(1.0, -2.0), 0.7};
  for (const double th : {1e-9, 5e-7, 9.99e-7, 1.001e-6, 2e-6, 1e-4, -1e-9, -9.99e-7, -1.001e-6}) {
    const double dt = 1.5;
    const Twist2 u{Vec2(0.8, -0.3), th / dt};
    const Pose2 y = integrate_pose(x, u, dt);
    const Pose2 ref = rk4_integrate(x, u, dt, 200);
    EXPECT_LT((y.p - ref.p).cwiseAbs().maxCoeff(), 1e-13) << "omega dt = " << th;
    EXPECT_LT(angle_distance(y.psi, ref.psi), 1e-13) << "omega dt = " << th;  // RK4 sums 200 heading steps
  }
}

TEST(IntegratePose, QuarterTurnArc) {
  // v = [1, 0], ω = π/2 for 1 s from the origin: a quarter circle of radius 2/π ending at (2/π, 2/π), heading π/2.
  const Pose2 y = integrate_pose(Pose2{}, Twist2{Vec2(1.0, 0.0), kPi / 2}, 1.0);
  EXPECT_NEAR(y.p(0), 2.0 / kPi, 1e-15);
  EXPECT_NEAR(y.p(1), 2.0 / kPi, 1e-15);
  EXPECT_NEAR(y.psi, kPi / 2, 1e-15);
}

RC_GTEST_PROP(IntegratePose, IsAFlowTwoHalfStepsEqualOneStep, ()) {
  const Pose2 x = *gen::pose(5.0);
  const Twist2 u = *gen::twist(1.0, 2.0);
  const double dt = *gen::real_in(0.0, 2.0);
  const Pose2 one = integrate_pose(x, u, dt);
  const Pose2 two = integrate_pose(integrate_pose(x, u, dt / 2), u, dt / 2);
  RC_ASSERT((one.p - two.p).cwiseAbs().maxCoeff() < 1e-12);
  RC_ASSERT(angle_distance(one.psi, two.psi) < 1e-12);
}

RC_GTEST_PROP(IntegratePose, WorldDisturbanceAddsItsDisplacement, ()) {
  const Pose2 x = *gen::pose(5.0);
  const Twist2 u = *gen::twist(1.0, 2.0);
  const double dt = *gen::real_in(0.0, 2.0);
  const Vec2 d(*gen::symmetric_real(0.5), *gen::symmetric_real(0.5));
  const Pose2 a = integrate_pose(x, u, dt);
  const Pose2 b = integrate_pose(x, u, dt, d);
  RC_ASSERT((b.p - (a.p + d * dt)).cwiseAbs().maxCoeff() < 1e-14);
  RC_ASSERT(a.psi == b.psi);
}

RC_GTEST_PROP(RelativeState, InvertsToTheWorldPose, ()) {
  const Pose2 a = *gen::pose(10.0), b = *gen::pose(10.0);
  const RelState x = relative_state(a, b);
  // p_2^g = p_1^g + R_1^g p_12^1, ψ_2 = ψ_1 + ψ_12
  RC_ASSERT((a.p + rotation(a.psi) * x.head<2>() - b.p).cwiseAbs().maxCoeff() < 1e-13);
  RC_ASSERT(angle_distance(a.psi + x(2), b.psi) < 1e-14);
  RC_ASSERT(x(2) > -kPi);
  RC_ASSERT(x(2) <= kPi);
  RC_ASSERT(near_rel(x.head<2>().norm(), (b.p - a.p).norm(), 1e-13));
  // robot 2's view: p_21^2 = −R_1^2 p_12^1 and ψ_21 = −ψ_12
  const RelState y = relative_state(b, a);
  RC_ASSERT((y.head<2>() + rotation(x(2)).transpose() * x.head<2>()).cwiseAbs().maxCoeff() < 1e-13);
  RC_ASSERT(angle_distance(y(2), -x(2)) < 1e-14);
}

// (3.7) end to end: the ranges between world tag positions p_i^g + R_i^g r equal d(x_12^1) for x = relative_state.
RC_GTEST_PROP(RelativeState, WorldTagRangesEqualRelativeModelRanges, ()) {
  const Pose2 a = *gen::pose(10.0), b = *gen::pose(10.0);
  const TagLayout layout = *gen::tag_layout_any_count();
  const RangeVector d = ranges(relative_state(a, b), layout);
  RC_ASSERT(d.size() == layout.self.cols() * layout.other.cols());
  for (Eigen::Index m = 0; m < layout.other.cols(); ++m)
    for (Eigen::Index n = 0; n < layout.self.cols(); ++n) {
      const Vec2 tag_n = a.p + rotation(a.psi) * layout.self.col(n);
      const Vec2 tag_m = b.p + rotation(b.psi) * layout.other.col(m);
      const double world = (tag_m - tag_n).norm();
      RC_ASSERT(std::abs(d(layout.range_index(int(n), int(m))) - world) < 1e-12);
      // Robot 2's estimator sees the same physical ranges with the roles (and the index order) swapped.
      const RangeVector d21 = ranges(relative_state(b, a), layout.swapped());
      RC_ASSERT(std::abs(d21(layout.swapped().range_index(int(m), int(n))) - world) < 1e-12);
    }
}

// twist_between is the inverse of integrate_pose: the twist it finds moves the first pose to the second
// (|ω dt| < π, where the wrapped heading change is the turned angle).
RC_GTEST_PROP(Se2, TwistBetweenInvertsTheIntegration, ()) {
  const Pose2 a = *gen::pose(10.0);
  const double dt = *rc::gen::inRange(1, 2000) * 1e-3;
  Twist2 u;
  u.v = Vec2(*rc::gen::inRange(-2000, 2000) * 1e-3, *rc::gen::inRange(-2000, 2000) * 1e-3);
  u.omega = *rc::gen::inRange(-3000, 3000) * 1e-3 / dt;
  const Pose2 b = integrate_pose(a, u, dt);
  const Twist2 w = twist_between(a, b, dt);
  RC_ASSERT(std::abs(w.omega - u.omega) * dt < 1e-12);
  RC_ASSERT((w.v - u.v).norm() * dt < 1e-11);
}

}  // namespace
