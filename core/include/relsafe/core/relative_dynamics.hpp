#pragma once
/// @file relative_dynamics.hpp
/// Relative motion of robot 2 seen from robot 1, thesis (3.4), and its Euler-discretized Jacobians
/// (4.26)–(4.27) used by the EKF. Robot 2's view of robot 1 is the same function with the roles swapped.
///
/// State x_12^1 = [p_12^1; ψ_12] (relative position in frame 1, relative heading ψ_2 − ψ_1).
/// Velocity-noise vector w = [w_1; w_2] ∈ R^6 enters as ũ_i = u_i + w_i.
#include <Eigen/Core>

#include "relsafe/core/se2.hpp"

namespace relsafe {

using RelState = Eigen::Vector3d;       ///< x_12^1 = [p_12^1; ψ_12]
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// x_12^1 from the two world poses: p_12^1 = (R_1^g)^T (p_2^g − p_1^g), ψ_12 = ψ_2 − ψ_1 (wrapped).
inline RelState relative_state(const Pose2& self, const Pose2& other) {
  RelState x;
  x.head<2>() = rotation(self.psi).transpose() * (other.p - self.p);
  x(2) = wrap_angle(other.psi - self.psi);
  return x;
}

/// (3.4): d/dt x_12^1 = [−[ω_1]_× p_12^1 + R_2^1 v_2 − v_1; ω_2 − ω_1].
inline RelState relative_dynamics(const RelState& x, const Twist2& u_self, const Twist2& u_other) {
  const Vec2 p = x.head<2>();
  RelState xdot;
  xdot.head<2>() = -u_self.omega * (unit_skew() * p) + rotation(x(2)) * u_other.v - u_self.v;
  xdot(2) = u_other.omega - u_self.omega;
  return xdot;
}

/// ∂f/∂x of (3.4): [−[ω_1]_×, R_2^1 [1]_× v_2; 0, 0] (continuous-time part of (4.26)).
inline Mat3 J_relative_dynamics_x(const RelState& x, const Twist2& u_self, const Twist2& u_other) {
  Mat3 A = Mat3::Zero();
  A.topLeftCorner<2, 2>() = -u_self.omega * unit_skew();
  A.block<2, 1>(0, 2) = rotation(x(2)) * unit_skew() * u_other.v;
  return A;
}

/// ∂f/∂w of (3.4) with w = [w_v1; w_ω1; w_v2; w_ω2]: [−I_2, −[1]_× p, R_2^1, 0; 0, −1, 0, 1] ((4.27) / T_s).
inline Mat36 J_relative_dynamics_w(const RelState& x) {
  Mat36 B = Mat36::Zero();
  B.block<2, 2>(0, 0) = -Mat2::Identity();
  B.block<2, 1>(0, 2) = -unit_skew() * x.head<2>();
  B.block<2, 2>(0, 3) = rotation(x(2));
  B(2, 2) = -1.0;
  B(2, 5) = 1.0;
  return B;
}

/// A_k = I_3 + T_s ∂f/∂x (4.26).
inline Mat3 discrete_transition_jacobian(const RelState& x, const Twist2& u_self, const Twist2& u_other, double Ts) {
  return Mat3::Identity() + Ts * J_relative_dynamics_x(x, u_self, u_other);
}

/// B_k = T_s ∂f/∂w (4.27).
inline Mat36 discrete_noise_jacobian(const RelState& x, double Ts) { return Ts * J_relative_dynamics_w(x); }

}  // namespace relsafe
