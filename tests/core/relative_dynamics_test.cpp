// relative_dynamics.hpp: the relative motion (3.4) against the world kinematics (3.1), and its Jacobians
// (4.26)-(4.27) against central finite differences.
#include "relsafe/core/relative_dynamics.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <numbers>

#include "relsafe/testing/checkers.hpp"
#include "relsafe/testing/generators.hpp"

namespace {
using namespace relsafe;
using relsafe::testing::central_difference_jacobian;
using relsafe::testing::matrices_close;
namespace gen = relsafe::testing;
using Vec6 = Eigen::Matrix<double, 6, 1>;
constexpr double kPi = std::numbers::pi;
constexpr double kStep = 1e-6;
constexpr double kTol = 1e-6;

// (3.4) with the velocity noise w = [w_v1; w_ω1; w_v2; w_ω2] added to the inputs (ũ_i = u_i + w_i, §4.4).
RelState f_with_noise(const RelState& x, const Twist2& u1, const Twist2& u2, const Vec6& w) {
  const Twist2 a{u1.v + w.segment<2>(0), u1.omega + w(2)};
  const Twist2 b{u2.v + w.segment<2>(3), u2.omega + w(5)};
  return relative_dynamics(x, a, b);
}

void expect_jacobians_match_fd(const RelState& x, const Twist2& u1, const Twist2& u2) {
  const Eigen::MatrixXd Jx_fd =
      central_difference_jacobian([&](const RelState& s) { return relative_dynamics(s, u1, u2); }, x, kStep);
  EXPECT_TRUE(matrices_close(J_relative_dynamics_x(x, u1, u2), Jx_fd, kTol));
  const Eigen::MatrixXd Jw_fd =
      central_difference_jacobian([&](const Vec6& w) { return f_with_noise(x, u1, u2, w); }, Vec6::Zero().eval(), kStep);
  EXPECT_TRUE(matrices_close(J_relative_dynamics_w(x), Jw_fd, kTol));
}

TEST(RelativeDynamics, ThesisExampleHeadOn) {
  // Robots facing each other (ψ_12 = π) 2 m apart, both driving forward at 1 m/s: closing speed 2 m/s.
  const RelState x(2.0, 0.0, kPi);
  const RelState xdot = relative_dynamics(x, Twist2{Vec2(1, 0), 0.0}, Twist2{Vec2(1, 0), 0.0});
  EXPECT_NEAR(xdot(0), -2.0, 1e-15);
  EXPECT_NEAR(xdot(1), 0.0, 1e-15);
  EXPECT_EQ(xdot(2), 0.0);
}

TEST(RelativeDynamics, RotationOfTheObserverSweepsThePosition) {
  // Robot 1 turning at ω with robot 2 at rest ahead: in frame 1, p moves as −ω [1]× p.
  const RelState x(1.0, 0.0, 0.3);
  const RelState xdot = relative_dynamics(x, Twist2{Vec2::Zero(), 0.5}, Twist2{});
  EXPECT_NEAR(xdot(0), 0.0, 1e-15);
  EXPECT_NEAR(xdot(1), -0.5, 1e-15);
  EXPECT_EQ(xdot(2), -0.5);
}

// (3.4) is the time derivative of relative_state along the world kinematics (3.1).
RC_GTEST_PROP(RelativeDynamics, IsTheDerivativeOfTheWorldRelativeState, ()) {
  const Pose2 a = *gen::pose(5.0), b = *gen::pose(5.0);
  const Twist2 ua = *gen::twist(1.0, 1.0), ub = *gen::twist(1.0, 1.0);
  const double h = 1e-5;
  const RelState xp = relative_state(integrate_pose(a, ua, h), integrate_pose(b, ub, h));
  const RelState xm = relative_state(integrate_pose(a, ua, -h), integrate_pose(b, ub, -h));
  RelState fd = (xp - xm) / (2 * h);
  fd(2) = std::remainder(xp(2) - xm(2), 2 * kPi) / (2 * h);
  RELSAFE_RC_CHECK(matrices_close(relative_dynamics(relative_state(a, b), ua, ub), fd, 1e-7));
}

// Over a finite horizon: RK4 on (3.4) reproduces the relative state of the exactly integrated poses.
RC_GTEST_PROP(RelativeDynamics, FlowMatchesExactWorldIntegration, ()) {
  const Pose2 a = *gen::pose(5.0), b = *gen::pose(5.0);
  const Twist2 ua = *gen::twist(1.0, 1.0), ub = *gen::twist(1.0, 1.0);
  const double T = *gen::real_in(0.1, 2.0);
  const int steps = 400;
  const double h = T / steps;
  RelState x = relative_state(a, b);
  for (int k = 0; k < steps; ++k) {
    const RelState k1 = relative_dynamics(x, ua, ub), k2 = relative_dynamics(x + 0.5 * h * k1, ua, ub),
                   k3 = relative_dynamics(x + 0.5 * h * k2, ua, ub), k4 = relative_dynamics(x + h * k3, ua, ub);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  const RelState truth = relative_state(integrate_pose(a, ua, T), integrate_pose(b, ub, T));
  RC_ASSERT((x.head<2>() - truth.head<2>()).cwiseAbs().maxCoeff() < 1e-8);
  RC_ASSERT(std::abs(std::remainder(x(2) - truth(2), 2 * kPi)) < 1e-12);
}

RC_GTEST_PROP(RelativeDynamicsJacobian, StateJacobianMatchesFiniteDifferences, ()) {
  const RelState x = *gen::relative_state(10.0);
  const Twist2 u1 = *gen::twist(2.0, 2.0), u2 = *gen::twist(2.0, 2.0);
  const Eigen::MatrixXd fd =
      central_difference_jacobian([&](const RelState& s) { return relative_dynamics(s, u1, u2); }, x, kStep);
  RELSAFE_RC_CHECK(matrices_close(J_relative_dynamics_x(x, u1, u2), fd, kTol));
}

RC_GTEST_PROP(RelativeDynamicsJacobian, NoiseJacobianMatchesFiniteDifferences, ()) {
  const RelState x = *gen::relative_state(10.0);
  const Twist2 u1 = *gen::twist(2.0, 2.0), u2 = *gen::twist(2.0, 2.0);
  const Eigen::MatrixXd fd =
      central_difference_jacobian([&](const Vec6& w) { return f_with_noise(x, u1, u2, w); }, Vec6::Zero().eval(), kStep);
  RELSAFE_RC_CHECK(matrices_close(J_relative_dynamics_w(x), fd, kTol));
}

RC_GTEST_PROP(RelativeDynamicsJacobian, DiscreteJacobiansAreEulerSteps, ()) {
  const RelState x = *gen::relative_state(10.0);
  const Twist2 u1 = *gen::twist(2.0, 2.0), u2 = *gen::twist(2.0, 2.0);
  const double Ts = *gen::real_in(0.001, 1.0);
  // A_k = I_3 + T_s ∂f/∂x (4.26), checked against the finite-difference Jacobian of the Euler map x ↦ x + T_s f(x).
  const Eigen::MatrixXd A_fd = central_difference_jacobian(
      [&](const RelState& s) { return RelState(s + Ts * relative_dynamics(s, u1, u2)); }, x, kStep);
  RELSAFE_RC_CHECK(matrices_close(discrete_transition_jacobian(x, u1, u2, Ts), A_fd, kTol));
  RELSAFE_RC_CHECK(
      matrices_close(discrete_transition_jacobian(x, u1, u2, Ts), Mat3(Mat3::Identity() + Ts * J_relative_dynamics_x(x, u1, u2)), 1e-15));
  // B_k = T_s ∂f/∂w (4.27)
  const Eigen::MatrixXd B_fd = central_difference_jacobian(
      [&](const Vec6& w) { return RelState(x + Ts * f_with_noise(x, u1, u2, w)); }, Vec6::Zero().eval(), kStep);
  RELSAFE_RC_CHECK(matrices_close(discrete_noise_jacobian(x, Ts), B_fd, kTol));
}

TEST(RelativeDynamicsJacobian, NamedEdgeCases) {
  const Twist2 u1{Vec2(0.3, -0.2), 0.15}, u2{Vec2(-0.5, 0.4), -0.1};
  expect_jacobians_match_fd(RelState(2.0, 0.0, kPi), u1, u2);             // heading exactly π (Example 1)
  expect_jacobians_match_fd(RelState(2.0, 0.0, -kPi + 1e-12), u1, u2);    // just across the wrap
  expect_jacobians_match_fd(RelState(0.0, 0.0, 0.0), u1, u2);             // coincident origins
  expect_jacobians_match_fd(RelState(1e-7, -1e-7, 0.5), Twist2{}, Twist2{});  // no motion at all
  expect_jacobians_match_fd(RelState(-7.0, 6.5, kPi / 2), u1, u2);        // far away
}

TEST(RelativeDynamicsJacobian, ThesisStructure) {
  // (4.27) column layout: ∂/∂w_v1 = −I, ∂/∂w_ω1 = [−[1]× p; −1], ∂/∂w_v2 = [R_2^1; 0], ∂/∂w_ω2 = [0; 1].
  const RelState x(1.5, -0.5, 0.4);
  const Mat36 B = J_relative_dynamics_w(x);
  EXPECT_TRUE(matrices_close(B.block<2, 2>(0, 0), -Mat2::Identity(), 0.0));
  EXPECT_TRUE(matrices_close(B.block<2, 1>(0, 2), Vec2(-0.5, -1.5), 1e-15));  // −[1]× [1.5, −0.5] = [−0.5, −1.5]
  EXPECT_TRUE(matrices_close(B.block<2, 2>(0, 3), rotation(0.4), 0.0));
  EXPECT_TRUE(matrices_close(B.block<1, 6>(2, 0), Eigen::Matrix<double, 1, 6>(0, 0, -1, 0, 0, 1), 0.0));
  EXPECT_TRUE(matrices_close(B.block<2, 1>(0, 5), Vec2::Zero(), 0.0));
}

}  // namespace
