// relative_dynamics.hpp: the relative motion (3.4) against the world kinematics (3.1), and its Jacobians
// (4.26)-(4.27) against central finite differences; the exact constant-twist step against the world
// poses integrated by the plant, its Jacobians (ω → 0, ω·Δt near π) and its composition; the closed-form
// process noise of white velocity noise against a quadrature of its defining integral, and its splitting.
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
using relsafe::testing::is_symmetric_psd;
using relsafe::testing::matrices_close;
namespace gen = relsafe::testing;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using relsafe::testing::kPi;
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
  const Eigen::MatrixXd Jw_fd = central_difference_jacobian([&](const Vec6& w) { return f_with_noise(x, u1, u2, w); },
                                                            Vec6::Zero().eval(), kStep);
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
  const Eigen::MatrixXd fd = central_difference_jacobian([&](const Vec6& w) { return f_with_noise(x, u1, u2, w); },
                                                         Vec6::Zero().eval(), kStep);
  RELSAFE_RC_CHECK(matrices_close(J_relative_dynamics_w(x), fd, kTol));
}

// The overloads given R = R(ψ₁₂) (one sincos shared by the EKF's prediction) are the same bits as those computing it.
RC_GTEST_PROP(RelativeDynamics, OverloadsGivenTheRotationAreBitIdentical, ()) {
  const RelState x = *gen::relative_state(10.0);
  const Twist2 u1 = *gen::twist(2.0, 2.0), u2 = *gen::twist(2.0, 2.0);
  const double Ts = *gen::real_in(0.001, 1.0);
  const Mat2 R = rotation(x(2));
  RC_ASSERT(relative_dynamics(x, R, u1, u2) == relative_dynamics(x, u1, u2));
  RC_ASSERT(J_relative_dynamics_x(R, u1, u2) == J_relative_dynamics_x(x, u1, u2));
  RC_ASSERT(J_relative_dynamics_w(x, R) == J_relative_dynamics_w(x));
  RC_ASSERT(discrete_transition_jacobian(R, u1, u2, Ts) == discrete_transition_jacobian(x, u1, u2, Ts));
  RC_ASSERT(discrete_noise_jacobian(x, R, Ts) == discrete_noise_jacobian(x, Ts));
  // A different rotation gives different dynamics (the overload uses the R it is given).
  const Mat2 R_other = rotation(x(2) + 0.5);
  RC_ASSERT(relative_dynamics(x, R_other, u1, u2) != relative_dynamics(x, u1, u2) || u2.v.norm() == 0.0);
}

RC_GTEST_PROP(RelativeDynamicsJacobian, DiscreteJacobiansAreEulerSteps, ()) {
  const RelState x = *gen::relative_state(10.0);
  const Twist2 u1 = *gen::twist(2.0, 2.0), u2 = *gen::twist(2.0, 2.0);
  const double Ts = *gen::real_in(0.001, 1.0);
  // A_k = I_3 + T_s ∂f/∂x (4.26), checked against the finite-difference Jacobian of the Euler map x ↦ x + T_s f(x).
  const Eigen::MatrixXd A_fd = central_difference_jacobian(
      [&](const RelState& s) { return RelState(s + Ts * relative_dynamics(s, u1, u2)); }, x, kStep);
  RELSAFE_RC_CHECK(matrices_close(discrete_transition_jacobian(x, u1, u2, Ts), A_fd, kTol));
  RELSAFE_RC_CHECK(matrices_close(discrete_transition_jacobian(x, u1, u2, Ts),
                                  Mat3(Mat3::Identity() + Ts * J_relative_dynamics_x(x, u1, u2)), 1e-15));
  // B_k = T_s ∂f/∂w (4.27)
  const Eigen::MatrixXd B_fd = central_difference_jacobian(
      [&](const Vec6& w) { return RelState(x + Ts * f_with_noise(x, u1, u2, w)); }, Vec6::Zero().eval(), kStep);
  RELSAFE_RC_CHECK(matrices_close(discrete_noise_jacobian(x, Ts), B_fd, kTol));
}

TEST(RelativeDynamicsJacobian, NamedEdgeCases) {
  const Twist2 u1{Vec2(0.3, -0.2), 0.15}, u2{Vec2(-0.5, 0.4), -0.1};
  expect_jacobians_match_fd(RelState(2.0, 0.0, kPi), u1, u2);                 // heading exactly π (Example 1)
  expect_jacobians_match_fd(RelState(2.0, 0.0, -kPi + 1e-12), u1, u2);        // just across the wrap
  expect_jacobians_match_fd(RelState(0.0, 0.0, 0.0), u1, u2);                 // coincident origins
  expect_jacobians_match_fd(RelState(1e-7, -1e-7, 0.5), Twist2{}, Twist2{});  // no motion at all
  expect_jacobians_match_fd(RelState(-7.0, 6.5, kPi / 2), u1, u2);            // far away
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

// ---------------------------------------------------------------------------- exact constant-twist step ----------

/// x⁺ with its heading unwrapped about `ref` (for finite differences across ±π).
RelState unwrapped_about(RelState x, double ref) {
  x(2) = ref + wrap_angle(x(2) - ref);
  return x;
}

Vec6 twists_vector(const Twist2& u1, const Twist2& u2) {
  Vec6 u;
  u << u1.v, u1.omega, u2.v, u2.omega;
  return u;
}

/// ∂x⁺/∂x and ∂x⁺/∂u of propagate_relative_state against central finite differences.
::testing::AssertionResult exact_step_jacobians_match_fd(const RelState& x, const Twist2& u1, const Twist2& u2,
                                                         double dt) {
  Mat3 Jx;
  Mat36 Ju;
  const RelState x1 = propagate_relative_state(x, u1, u2, dt, &Jx, &Ju);
  const Eigen::MatrixXd Jx_fd = central_difference_jacobian(
      [&](const RelState& s) { return unwrapped_about(propagate_relative_state(s, u1, u2, dt), x1(2)); }, x, kStep);
  const Eigen::MatrixXd Ju_fd = central_difference_jacobian(
      [&](const Vec6& u) {
        const Twist2 a{u.segment<2>(0), u(2)}, b{u.segment<2>(3), u(5)};
        return unwrapped_about(propagate_relative_state(x, a, b, dt), x1(2));
      },
      twists_vector(u1, u2), kStep);
  if (auto r = matrices_close(Jx, Jx_fd, kTol); !r) return r << " (d x+/d x)";
  if (auto r = matrices_close(Ju, Ju_fd, kTol); !r) return r << " (d x+/d u)";
  return ::testing::AssertionSuccess();
}

void expect_exact_step_jacobians_match_fd(const RelState& x, const Twist2& u1, const Twist2& u2, double dt) {
  EXPECT_TRUE(exact_step_jacobians_match_fd(x, u1, u2, dt))
      << "x = " << x.transpose() << ", omega dt = " << u1.omega * dt << ", " << u2.omega * dt << ", dt = " << dt;
}

// The relative pose moved by the step is the relative pose of the two world poses the plant integrates.
RC_GTEST_PROP(ExactStep, IsTheRelativeStateOfTheIntegratedWorldPoses, ()) {
  const Pose2 a = *gen::pose(5.0), b = *gen::pose(5.0);
  const Twist2 ua = *gen::twist(1.0, 2.0), ub = *gen::twist(1.0, 2.0);
  const double dt = *gen::real_in(0.0, 3.0);
  const RelState x1 = propagate_relative_state(relative_state(a, b), ua, ub, dt);
  const RelState truth = relative_state(integrate_pose(a, ua, dt), integrate_pose(b, ub, dt));
  RC_ASSERT((x1.head<2>() - truth.head<2>()).cwiseAbs().maxCoeff() < 1e-12);
  RC_ASSERT(std::abs(wrap_angle(x1(2) - truth(2))) < 1e-12);
}

// exp(ξ a) exp(ξ b) = exp(ξ (a + b)): two steps are one, so a log at 50 Hz and one at 1 Hz predict alike.
RC_GTEST_PROP(ExactStep, StepsCompose, ()) {
  const RelState x = *gen::relative_state(5.0);
  const Twist2 u1 = *gen::twist(1.0, 2.0), u2 = *gen::twist(1.0, 2.0);
  const double dt1 = *gen::real_in(0.0, 1.5), dt2 = *gen::real_in(0.0, 1.5);
  Mat3 J1, J2, J12;
  const RelState a = propagate_relative_state(propagate_relative_state(x, u1, u2, dt1, &J1), u1, u2, dt2, &J2);
  const RelState b = propagate_relative_state(x, u1, u2, dt1 + dt2, &J12);
  RC_ASSERT((a.head<2>() - b.head<2>()).cwiseAbs().maxCoeff() < 1e-12);
  RC_ASSERT(std::abs(wrap_angle(a(2) - b(2))) < 1e-12);
  RELSAFE_RC_CHECK(matrices_close(Mat3(J2 * J1), J12, 1e-12));  // chain rule of the flow
}

// For a short step the exact motion is the Euler step up to O(Δt²), and its Jacobians are (4.26)–(4.27)'s.
RC_GTEST_PROP(ExactStep, ShortStepsAreTheEulerStep, ()) {
  const RelState x = *gen::relative_state(5.0);
  const Twist2 u1 = *gen::twist(1.0, 1.0), u2 = *gen::twist(1.0, 1.0);
  const double dt = 1e-4;
  Mat3 Jx;
  Mat36 Ju;
  const RelState exact = propagate_relative_state(x, u1, u2, dt, &Jx, &Ju);
  const RelState euler = x + dt * relative_dynamics(x, u1, u2);
  const double scale = 1.0 + x.head<2>().norm();
  RC_ASSERT((exact.head<2>() - euler.head<2>()).norm() < 10.0 * dt * dt * scale);  // O(Δt²)
  RELSAFE_RC_CHECK(matrices_close(Jx, discrete_transition_jacobian(x, u1, u2, dt), 1e-7));
  RELSAFE_RC_CHECK(matrices_close(Ju, discrete_noise_jacobian(x, dt), 1e-7));
}

RC_GTEST_PROP(ExactStepJacobian, MatchFiniteDifferences, ()) {
  const RelState x = *gen::relative_state(8.0);
  const Twist2 u1 = *gen::twist(1.5, 2.0), u2 = *gen::twist(1.5, 2.0);
  const double dt = *gen::real_in(0.0, 2.0);
  RELSAFE_RC_CHECK(exact_step_jacobians_match_fd(x, u1, u2, dt));
}

TEST(ExactStepJacobian, NamedEdgeCases) {
  const RelState x(2.0, -1.0, 0.7);
  const Vec2 v1(0.4, -0.1), v2(-0.3, 0.5);
  const double dt = 1.0;
  for (const double th : {0.0, 1e-9, -1e-7, 1e-6, 1e-3, 0.4999, 0.5, 0.5001, 0.999, 1.0, 1.001, kPi - 1e-9, kPi,
                          -kPi + 1e-6, kPi + 1e-3, 2.5, 6.0}) {
    expect_exact_step_jacobians_match_fd(x, {v1, th}, {v2, 0.3}, dt);   // robot 1 turns by θ in the step
    expect_exact_step_jacobians_match_fd(x, {v1, -0.2}, {v2, th}, dt);  // robot 2 does
    expect_exact_step_jacobians_match_fd(x, {v1, th}, {v2, th}, dt);    // both, same rate
  }
  expect_exact_step_jacobians_match_fd(RelState(2.0, 0.0, kPi), {v1, 1.4}, {v2, -1.4}, 1.0);  // heading at the wrap
  expect_exact_step_jacobians_match_fd(RelState(0.0, 0.0, 0.0), {v1, 0.8}, {v2, 0.1}, 0.7);   // coincident origins
  expect_exact_step_jacobians_match_fd(x, Twist2{}, Twist2{}, 1.0);                           // no motion
}

TEST(ExactStep, HalfAngleCoefficientsAreThePlantsToRounding) {
  for (double th = -7.0; th <= 7.0; th += 0.01237) {
    const Se2ExpCoefficients p = se2_exp_coefficients(th), h = se2_exp_coefficients_half_angle(th);
    EXPECT_NEAR(h.a, p.a, 4e-16) << th;
    EXPECT_NEAR(h.b, p.b, 4e-16) << th;
    EXPECT_NEAR(h.sin_th, p.sin_th, 4e-16) << th;
    EXPECT_EQ(h.cos_th, p.cos_th) << th;
    EXPECT_NEAR(h.sin_th, std::sin(th), 4e-16) << th;
    EXPECT_NEAR(h.cos_th, std::cos(th), 4e-16) << th;
  }
}

TEST(ExactStep, SeriesAndClosedFormAgreeAcrossTheSwitch) {
  // The coefficients and their derivatives switch from series to closed form at |θ| = 1e-6 and 0.5: both
  // sides of each switch agree to rounding.
  for (const double th0 : {1e-6, 0.5}) {
    const double lo = std::nextafter(th0, 0.0), hi = th0;
    const Se2ExpCoefficients a = se2_exp_coefficients(lo), b = se2_exp_coefficients(hi);
    const Se2ExpCoefficientDerivatives da = se2_exp_coefficient_derivatives(lo, a),
                                       db = se2_exp_coefficient_derivatives(hi, b);
    EXPECT_NEAR(a.a, b.a, 1e-15);
    EXPECT_NEAR(a.b, b.b, 1e-15);
    EXPECT_NEAR(da.da, db.da, 2e-15);
    EXPECT_NEAR(da.db, db.db, 2e-15);
  }
}

// ---------------------------------------------------------------------------- continuous process noise -----------

/// The defining integral Q_d = ∫₀^Δt Φ(Δt, s) G(s) Q_c G(s)ᵀ Φ(Δt, s)ᵀ ds by composite Gauss–Legendre
/// (3 nodes on each of `panels` panels), with x(s), Φ(Δt, s) from propagate_relative_state and G =
/// J_relative_dynamics_w: the oracle of the closed form, written from the definition.
Mat3 process_noise_by_quadrature(const RelState& x, const Twist2& u1, const Twist2& u2, double dt,
                                 const VelocityNoiseDensity& q1, const VelocityNoiseDensity& q2, int panels) {
  const Eigen::Matrix<double, 6, 1> qc = velocity_noise_density_diagonal(q1, q2);
  const double node[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}, weight[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  Mat3 Q = Mat3::Zero();
  const double h = dt / panels;
  for (int k = 0; k < panels; ++k)
    for (int j = 0; j < 3; ++j) {
      const double s = h * (k + 0.5 + 0.5 * node[j]);
      const RelState xs = propagate_relative_state(x, u1, u2, s);
      Mat3 Phi;
      propagate_relative_state(xs, u1, u2, dt - s, &Phi);
      const Mat36 JG = Phi * J_relative_dynamics_w(xs);
      Q += 0.5 * h * weight[j] * (JG * qc.asDiagonal() * JG.transpose());
    }
  return Q;
}

void expect_closed_form_matches_quadrature(const RelState& x, const Twist2& u1, const Twist2& u2, double dt) {
  SCOPED_TRACE(::testing::Message() << "omega dt = " << u1.omega * dt << ", " << u2.omega * dt << ", dt = " << dt);
  const VelocityNoiseDensity q1{0.01, 0.02}, q2{0.03, 0.005};
  const Mat3 Q = process_noise_covariance(x, u1, u2, dt, q1, q2);
  const Mat3 ref = process_noise_by_quadrature(x, u1, u2, dt, q1, q2, 64);
  EXPECT_TRUE(matrices_close(Q, ref, 1e-10 * ref.cwiseAbs().maxCoeff()));
  EXPECT_TRUE(is_symmetric_psd(Q, 1e-14));
}

RC_GTEST_PROP(ProcessNoise, ClosedFormIsTheDefiningIntegral, ()) {
  const RelState x = *gen::relative_state(6.0);
  const Twist2 u1 = *gen::twist(1.0, 2.0), u2 = *gen::twist(1.0, 2.0);
  const double dt = *gen::real_in(0.01, 2.0);
  const VelocityNoiseDensity q1{*gen::real_in(0.0, 0.05), *gen::real_in(0.0, 0.05)};
  const VelocityNoiseDensity q2{*gen::real_in(0.0, 0.05), *gen::real_in(0.0, 0.05)};
  const Mat3 Q = process_noise_covariance(x, u1, u2, dt, q1, q2);
  const Mat3 ref = process_noise_by_quadrature(x, u1, u2, dt, q1, q2, 64);
  RELSAFE_RC_CHECK(matrices_close(Q, ref, 1e-10 * std::max(1e-12, ref.cwiseAbs().maxCoeff())));
}

TEST(ProcessNoise, ClosedFormNamedEdgeCases) {
  const RelState x(2.5, -1.0, 0.7);
  const Vec2 v1(0.4, -0.1), v2(-0.3, 0.5);
  // θ = ω Δt at 0, at the series switches (1e-6 and 0.5), near π, beyond 2π; turns at 80°/s over 1 s.
  for (const double th : {0.0, 1e-9, 1e-6, 1e-3, 0.4999, 0.5, 0.5001, 1.0, kPi - 1e-6, kPi, 1.4, 6.0, 7.0}) {
    expect_closed_form_matches_quadrature(x, {v1, th}, {v2, 0.3}, 1.0);
    expect_closed_form_matches_quadrature(x, {v1, -0.2}, {v2, -th}, 1.0);
    expect_closed_form_matches_quadrature(x, {v1, th}, {v2, th}, 1.0);
  }
  expect_closed_form_matches_quadrature(x, Twist2{}, Twist2{}, 0.5);
}

// Q_d over Δt₁ + Δt₂ = Φ₂ Q_d(Δt₁) Φ₂ᵀ + Q_d(Δt₂): the noise of a step does not depend on how it is split.
RC_GTEST_PROP(ProcessNoise, SplittingAStepGivesTheSameNoise, ()) {
  const RelState x = *gen::relative_state(6.0);
  const Twist2 u1 = *gen::twist(1.0, 2.0), u2 = *gen::twist(1.0, 2.0);
  const double dt1 = *gen::real_in(0.0, 1.0), dt2 = *gen::real_in(0.0, 1.0);
  const VelocityNoiseDensity q1{0.01, 0.02}, q2{0.03, 0.005};
  const RelState x1 = propagate_relative_state(x, u1, u2, dt1);
  Mat3 Phi2;
  propagate_relative_state(x1, u1, u2, dt2, &Phi2);
  const Mat3 split = Phi2 * process_noise_covariance(x, u1, u2, dt1, q1, q2) * Phi2.transpose() +
                     process_noise_covariance(x1, u1, u2, dt2, q1, q2);
  const Mat3 whole = process_noise_covariance(x, u1, u2, dt1 + dt2, q1, q2);
  RELSAFE_RC_CHECK(matrices_close(split, whole, 1e-12 * std::max(1e-12, whole.cwiseAbs().maxCoeff())));
}

// A robot's arc moments computed once (step_twist(u, dt, true), shared by every prediction it takes part in)
// are those process_noise_covariance computes from the twists, bit for bit, and so is the noise made from them;
// without with_arc there are none.
RC_GTEST_PROP(ProcessNoise, SharedArcMomentsAreTheOnesComputedFromTheTwists, ()) {
  const RelState x = *gen::relative_state(6.0);
  const Twist2 u1 = *gen::twist(1.0, *rc::gen::element(1e-8, 0.3, 2.0)), u2 = *gen::twist(1.0, 2.0);
  const double dt = *gen::real_in(0.01, 2.0);
  const VelocityNoiseDensity q1{*gen::real_in(0.0, 0.05), *gen::real_in(0.0, 0.05)};
  const VelocityNoiseDensity q2{*gen::real_in(0.0, 0.05), *gen::real_in(0.0, 0.05)};
  const StepTwist s1 = step_twist(u1, dt, true), s2 = step_twist(u2, dt, true);
  RC_ASSERT(s1.has_arc && s2.has_arc && !step_twist(u1, dt).has_arc);
  const relsafe::detail::ArcMoments z1 = relsafe::detail::arc_moments(u1.v, u1.omega * dt, s1.c, dt);
  RC_ASSERT(s1.arc.first == z1.first);
  RC_ASSERT(s1.arc.second == z1.second);
  const relsafe::detail::RelativeMotion mo = relsafe::detail::relative_motion(x, s1, s2, dt);
  const Mat3 from_twists = relsafe::detail::process_noise_covariance(mo, u1, u2, dt, q1, q2);
  RC_ASSERT(relsafe::detail::process_noise_covariance(mo, s1.arc, s2.arc, dt, q1, q2) == from_twists);
  RC_ASSERT(process_noise_covariance(x, u1, u2, dt, q1, q2) == from_twists);
}

// The first-order form Δt G Q_c Gᵀ is the closed form to O(Δt²); linear noise alone is exact at any Δt
// (an isotropic q_lin Δt on the position).
TEST(ProcessNoise, FirstOrderFormAndLinearNoise) {
  const RelState x(2.5, -1.0, 0.7);
  const Twist2 u1{Vec2(0.4, -0.1), 1.2}, u2{Vec2(-0.3, 0.5), -0.9};
  const VelocityNoiseDensity q1{0.01, 0.02}, q2{0.03, 0.005};
  for (const double dt : {1e-2, 1e-3}) {
    const Mat3 exact = process_noise_covariance(x, u1, u2, dt, q1, q2);
    const Mat3 first = process_noise_covariance_first_order(x, dt, q1, q2);
    EXPECT_LT((exact - first).cwiseAbs().maxCoeff(), 20.0 * dt * dt * exact.cwiseAbs().maxCoeff() / dt) << dt;
  }
  const Mat3 lin = process_noise_covariance(x, u1, u2, 2.0, {0.01, 0.0}, {0.03, 0.0});
  Mat3 expected = Mat3::Zero();
  expected.topLeftCorner<2, 2>() = 0.08 * Mat2::Identity();
  EXPECT_TRUE(matrices_close(lin, expected, 1e-16));
}

}  // namespace
