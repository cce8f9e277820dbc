// unicycle.hpp: the point-offset map between a unicycle's (v, ω) and the velocity of the point l ahead
// of its wheel axis — inverse pair, Jacobian against finite differences of the exact SE(2) motion, the
// body-frame box of the limits, the inflated radius and the offset points' relative position.
#include "relsafe/core/unicycle.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "relsafe/testing/checkers.hpp"
#include "relsafe/testing/generators.hpp"

namespace {
using namespace relsafe;
using relsafe::testing::central_difference_jacobian;
using relsafe::testing::matrices_close;
namespace gen = relsafe::testing;

RC_GTEST_PROP(Unicycle, SiToUniAndBackAreInverse, ()) {
  const double psi = *gen::heading(), l = *gen::real_in(0.01, 0.5);
  const Vec2 q_dot(*gen::symmetric_real(1.0), *gen::symmetric_real(1.0));
  const UnicycleInput u = si_to_uni(q_dot, psi, l);
  RELSAFE_RC_CHECK(matrices_close(uni_to_si(u, psi, l), q_dot, 1e-14));
  const UnicycleInput u2{*gen::symmetric_real(1.0), *gen::symmetric_real(3.0)};
  const UnicycleInput back = si_to_uni(uni_to_si(u2, psi, l), psi, l);
  RC_ASSERT(std::abs(back.v - u2.v) <= 1e-14);
  RC_ASSERT(std::abs(back.omega - u2.omega) <= 1e-13 / l);
}

RC_GTEST_PROP(Unicycle, OffsetPointMovesWithUniToSi, ()) {
  // d/dt q(exp motion) at t = 0, by central differences of the exact SE(2) integration, is J(ψ)[v; ω].
  const Pose2 x = *gen::pose(5.0);
  const double l = *gen::real_in(0.01, 0.5);
  const UnicycleInput u{*gen::symmetric_real(1.0), *gen::symmetric_real(2.0)};
  const double dt = 1e-5;
  const Vec2 rate =
      (offset_point(integrate_pose(x, u.twist(), dt), l) - offset_point(integrate_pose(x, u.twist(), -dt), l)) /
      (2.0 * dt);
  RELSAFE_RC_CHECK(matrices_close(rate, uni_to_si(u, x.psi, l), 1e-8));
  // and the Jacobian of (v, ω) ↦ q̇ is J(ψ) (it is linear: the difference quotient is exact up to rounding)
  const auto q_rate = [&](const Vec2& vw) { return uni_to_si(UnicycleInput{vw.x(), vw.y()}, x.psi, l); };
  RELSAFE_RC_CHECK(
      matrices_close(central_difference_jacobian(q_rate, Vec2(u.v, u.omega)), J_offset_rate_input(x.psi, l), 1e-8));
  RC_ASSERT(std::abs(J_offset_rate_input(x.psi, l).determinant() - l) <= 1e-15);
}

RC_GTEST_PROP(Unicycle, BodyFrameMapIsTheWorldMapRotated, ()) {
  const double psi = *gen::heading(), l = *gen::real_in(0.01, 0.5);
  const Vec2 q_dot_body(*gen::symmetric_real(1.0), *gen::symmetric_real(1.0));
  const UnicycleInput a = body_si_to_uni(q_dot_body, l);
  const UnicycleInput b = si_to_uni(rotation(psi) * q_dot_body, psi, l);
  RC_ASSERT(std::abs(a.v - b.v) <= 1e-14);
  RC_ASSERT(std::abs(a.omega - b.omega) <= 1e-14 / l);
  RELSAFE_RC_CHECK(matrices_close(uni_to_body_si(a, l), q_dot_body, 1e-15));
}

RC_GTEST_PROP(Unicycle, TheBoxIsExactlyTheLimits, ()) {
  const double v_max = *gen::real_in(0.05, 1.0), w_max = *gen::real_in(0.1, 4.0), l = *gen::real_in(0.01, 0.5);
  const VelocityBox box = unicycle_velocity_box(v_max, w_max, l);
  const Vec2 q = *gen::velocity_in_box(box);  // any filtered velocity of the offset point ...
  const UnicycleInput u = body_si_to_uni(q, l);
  RC_ASSERT(std::abs(u.v) <= v_max);  // ... is a unicycle input within its limits, unsaturated
  RC_ASSERT(std::abs(u.omega) <= w_max * (1.0 + 1e-15));
  // and the box's corners are the limits themselves
  const UnicycleInput c = body_si_to_uni(box.hi, l);
  RC_ASSERT(c.v == v_max);
  RC_ASSERT(std::abs(c.omega - w_max) <= 1e-15 * w_max);
}

RC_GTEST_PROP(Unicycle, InflatedRadiusKeepsTheDiscsApart, ()) {
  const double rho = *gen::real_in(0.05, 0.5), l = *gen::real_in(0.01, 0.3);
  const double R = inflated_safety_radius(rho, l);
  const Pose2 xi = *gen::pose(3.0);
  Pose2 xj = *gen::pose(3.0);
  const Vec2 qi = offset_point(xi, l);
  Vec2 qj = offset_point(xj, l);
  // Put q_j at distance 2R (the barrier's boundary) or beyond from q_i, whatever the headings.
  const Vec2 dir = (qj - qi).norm() > 1e-9 ? Vec2((qj - qi).normalized()) : Vec2(1.0, 0.0);
  qj = qi + (2.0 * R + *gen::real_in(0.0, 1.0)) * dir;
  xj.p = qj - l * Vec2(std::cos(xj.psi), std::sin(xj.psi));
  RC_ASSERT((xi.p - xj.p).norm() >= 2.0 * rho - 1e-12);
}

TEST(Unicycle, InflationIsTightHeadOn) {
  // Facing each other on a line: the centres are 2l closer than the offset points.
  const double rho = 0.1, l = 0.05, R = inflated_safety_radius(rho, l);
  const Pose2 a{Vec2(0.0, 0.0), 0.0}, b{Vec2(2.0 * R + 2.0 * l, 0.0), std::numbers::pi};
  EXPECT_NEAR((offset_point(a, l) - offset_point(b, l)).norm(), 2.0 * R, 1e-15);
  EXPECT_NEAR((a.p - b.p).norm() - 2.0 * l, 2.0 * R, 1e-15);
  EXPECT_NEAR(2.0 * R - 2.0 * l, 2.0 * rho, 1e-15);
}

RC_GTEST_PROP(Unicycle, OffsetRelativePositionIsTheOffsetPointsInFrameOne, ()) {
  const Pose2 a = *gen::pose(4.0), b = *gen::pose(4.0);
  const double l = *gen::real_in(0.01, 0.5);
  const Vec2 expected = rotation(a.psi).transpose() * (offset_point(b, l) - offset_point(a, l));
  RELSAFE_RC_CHECK(matrices_close(offset_relative_position(relative_state(a, b), l), expected, 1e-13));
}

TEST(Unicycle, NamedValues) {
  // Heading +y, l = 0.1: a forward velocity of q is v, a leftward one (−x in the world) is ω = 0.5/0.1.
  const UnicycleInput u = si_to_uni(Vec2(-0.5, 0.2), std::numbers::pi / 2, 0.1);
  EXPECT_NEAR(u.v, 0.2, 1e-15);
  EXPECT_NEAR(u.omega, 5.0, 1e-14);
  EXPECT_EQ(unicycle_velocity_box(0.2, 2.0, 0.05).lo, Vec2(-0.2, -0.1));
  EXPECT_EQ(offset_point(Pose2{Vec2(1.0, 2.0), 0.0}, 0.1), Vec2(1.1, 2.0));
}

}  // namespace
