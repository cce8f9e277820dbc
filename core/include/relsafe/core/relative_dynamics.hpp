#pragma once
/// @file relative_dynamics.hpp
/// Relative motion of robot 2 seen from robot 1, thesis (3.4): its Euler-discretized Jacobians
/// (4.26)–(4.27), the exact motion over any Δt under constant body twists (the SE(2) exponential of
/// each robot's twist, with its Jacobians) and the process noise of white velocity noise over Δt
/// (docs/theory.md, "Prediction"). Robot 2's view of robot 1 is the same function with the roles swapped.
///
/// State x_12^1 = [p_12^1; ψ_12] (relative position in frame 1, relative heading ψ_2 − ψ_1).
/// Velocity-noise vector w = [w_1; w_2] ∈ R^6 enters as ũ_i = u_i + w_i.
#include <Eigen/Core>

#include <cmath>

#include "relsafe/core/se2.hpp"

namespace relsafe {

using RelState = Eigen::Vector3d;  ///< x_12^1 = [p_12^1; ψ_12]
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// relative_state with R_self_t = R(ψ_self)ᵀ = (R_1^g)ᵀ already computed (the same bits).
inline RelState relative_state(const Pose2& self, const Pose2& other, const Mat2& R_self_t) {
  RelState x;
  x.head<2>() = R_self_t * (other.p - self.p);
  x(2) = wrap_angle(other.psi - self.psi);
  return x;
}

/// x_12^1 from the two world poses: p_12^1 = (R_1^g)^T (p_2^g − p_1^g), ψ_12 = ψ_2 − ψ_1 (wrapped).
inline RelState relative_state(const Pose2& self, const Pose2& other) {
  RelState x;  // the overload's operations (a Mat2 built from the transpose trips GCC 12's -Wmaybe-uninitialized)
  x.head<2>() = rotation(self.psi).transpose() * (other.p - self.p);
  x(2) = wrap_angle(other.psi - self.psi);
  return x;
}

/// (3.4): d/dt x_12^1 = [−[ω_1]_× p_12^1 + R_2^1 v_2 − v_1; ω_2 − ω_1], R_2^1 = rotation(x(2)) given (the
/// overloads with R take it from a caller that needs it more than once, bit for bit the same).
inline RelState relative_dynamics(const RelState& x, const Mat2& R_21, const Twist2& u_self, const Twist2& u_other) {
  const Vec2 p = x.head<2>();
  RelState xdot;
  xdot.head<2>() = -u_self.omega * (unit_skew() * p) + R_21 * u_other.v - u_self.v;
  xdot(2) = u_other.omega - u_self.omega;
  return xdot;
}
inline RelState relative_dynamics(const RelState& x, const Twist2& u_self, const Twist2& u_other) {
  return relative_dynamics(x, rotation(x(2)), u_self, u_other);
}

/// ∂f/∂x of (3.4): [−[ω_1]_×, R_2^1 [1]_× v_2; 0, 0] (continuous-time part of (4.26)).
inline Mat3 J_relative_dynamics_x(const Mat2& R_21, const Twist2& u_self, const Twist2& u_other) {
  Mat3 A = Mat3::Zero();
  A.topLeftCorner<2, 2>() = -u_self.omega * unit_skew();
  A.block<2, 1>(0, 2) = R_21 * unit_skew() * u_other.v;
  return A;
}
inline Mat3 J_relative_dynamics_x(const RelState& x, const Twist2& u_self, const Twist2& u_other) {
  return J_relative_dynamics_x(rotation(x(2)), u_self, u_other);
}

/// ∂f/∂w of (3.4) with w = [w_v1; w_ω1; w_v2; w_ω2]: [−I_2, −[1]_× p, R_2^1, 0; 0, −1, 0, 1] ((4.27) / T_s).
inline Mat36 J_relative_dynamics_w(const RelState& x, const Mat2& R_21) {
  Mat36 B = Mat36::Zero();
  B.block<2, 2>(0, 0) = -Mat2::Identity();
  B.block<2, 1>(0, 2) = -unit_skew() * x.head<2>();
  B.block<2, 2>(0, 3) = R_21;
  B(2, 2) = -1.0;
  B(2, 5) = 1.0;
  return B;
}
inline Mat36 J_relative_dynamics_w(const RelState& x) { return J_relative_dynamics_w(x, rotation(x(2))); }

/// A_k = I_3 + T_s ∂f/∂x (4.26).
inline Mat3 discrete_transition_jacobian(const Mat2& R_21, const Twist2& u_self, const Twist2& u_other, double Ts) {
  return Mat3::Identity() + Ts * J_relative_dynamics_x(R_21, u_self, u_other);
}
inline Mat3 discrete_transition_jacobian(const RelState& x, const Twist2& u_self, const Twist2& u_other, double Ts) {
  return discrete_transition_jacobian(rotation(x(2)), u_self, u_other, Ts);
}

/// B_k = T_s ∂f/∂w (4.27).
inline Mat36 discrete_noise_jacobian(const RelState& x, const Mat2& R_21, double Ts) {
  return Ts * J_relative_dynamics_w(x, R_21);
}
inline Mat36 discrete_noise_jacobian(const RelState& x, double Ts) {
  return discrete_noise_jacobian(x, rotation(x(2)), Ts);
}

namespace detail {

/// ∫₀^Δt z(τ) dτ and ∫₀^Δt z(τ) z(τ)ᵀ dτ for the arc z(τ) = V(−ωτ) v τ (complex: v (1 − e^{−iωτ})/(iω)),
/// the displacement of a robot over the last τ of the step, in its end frame; θ = ωΔt:
///   ∫ z = Δt² (α − iθμ) v,   ∫ |z|² = 2 |v|² Δt³ μ,   ∫ z² = −v² Δt³ (g_re + i g_im)   (v complex),
/// α = (1 − cos θ)/θ², μ = (θ − sin θ)/θ³, g_re = (θ − 2 sin θ + sin θ cos θ)/θ³, g_im = (1 − cos θ)²/θ³,
/// and ∫ z zᵀ = ½ ∫|z|² I + ½ [Re ∫z², Im ∫z²; Im ∫z², −Re ∫z²]. μ and g_re by Taylor series below
/// |θ| = 0.5 (where the quotients cancel).
struct ArcMoments {
  Vec2 first;   ///< ∫ z dτ
  Mat2 second;  ///< ∫ z zᵀ dτ
};

inline ArcMoments arc_moments(const Vec2& v, double th, const Se2ExpCoefficients& c, double dt) {
  double alpha, mu, g_re, g_im;
  const double t = th * th;
  if (std::abs(th) < 1e-6) {  // b/θ and b²/θ by their series (θ may be 0)
    alpha = 0.5 - t / 24.0;
    g_im = th / 4.0;
  } else {
    const double inv_th = 1.0 / th;
    alpha = c.b * inv_th;
    g_im = c.b * c.b * inv_th;
  }
  if (std::abs(th) < 0.5) {
    // μ = Σ_{k≥0} (−1)^k θ^{2k}/(2k+3)!,  g_re = Σ_{j≥1} (−1)^j (2^{2j} − 2) θ^{2j−2}/(2j+1)!, in θ² by
    // Estrin's scheme (short dependency chains); the first omitted terms are < 2e-16 relative at
    // |θ| = 0.5, where the closed forms below lose at most ~1e-14 to cancellation.
    const double t2 = t * t, t4 = t2 * t2;
    mu = ((1.0 / 6.0 - t / 120.0) + t2 * (1.0 / 5040.0 - t / 362880.0)) +
         t4 * ((1.0 / 39916800.0 - t / 6227020800.0) + t2 * (1.0 / 1307674368000.0));
    g_re = ((-1.0 / 3.0 + t * (7.0 / 60.0)) + t2 * (-31.0 / 2520.0 + t * (127.0 / 181440.0))) +
           t4 * ((-73.0 / 2851200.0 + t * (2047.0 / 3113510400.0)) +
                 t2 * (-8191.0 / 653837184000.0 + t * (4681.0 / 25406244864000.0)));
  } else {
    const double inv_t = 1.0 / t;
    mu = (1.0 - c.a) * inv_t;
    g_re = (th - c.sin_th * (2.0 - c.cos_th)) * inv_t / th;
  }
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  const double beta = th * mu;
  ArcMoments m;
  m.first = dt2 * Vec2(alpha * v(0) + beta * v(1), alpha * v(1) - beta * v(0));
  const double v2_re = v(0) * v(0) - v(1) * v(1), v2_im = 2.0 * v(0) * v(1);
  const double Z_re = -dt3 * (v2_re * g_re - v2_im * g_im), Z_im = -dt3 * (v2_re * g_im + v2_im * g_re);
  const double half_abs = dt3 * v.squaredNorm() * mu;  // ½ ∫|z|²
  m.second << half_abs + 0.5 * Z_re, 0.5 * Z_im, 0.5 * Z_im, half_abs - 0.5 * Z_re;
  return m;
}

}  // namespace detail

/// One robot's measured twist held over a step of dt and, for the exact prediction, the coefficients of its
/// SE(2) exponential at θ = ω dt (se2_exp_coefficients_half_angle): computed once per robot and step, they
/// serve every relative prediction the robot takes part in, as own twist or as the other's.
/// With `with_arc` (the exact prediction's continuous process noise) also the moments of the robot's arc over
/// the step, detail::arc_moments(u.v, ω dt, c, dt): each depends on one robot's twist alone, so both EKFs of
/// a pair (and every pair of a robot) read the same values, computed once.
struct StepTwist {
  Twist2 u{};
  Se2ExpCoefficients c{};                              ///< read by the exact prediction only
  detail::ArcMoments arc{Vec2::Zero(), Mat2::Zero()};  ///< valid when has_arc
  bool has_arc = false;
};
inline StepTwist step_twist(const Twist2& u, double dt, bool with_arc = false) {
  StepTwist s{u, se2_exp_coefficients_half_angle(u.omega * dt)};
  if (with_arc) {
    s.arc = detail::arc_moments(u.v, u.omega * dt, s.c, dt);
    s.has_arc = true;
  }
  return s;
}

namespace detail {

/// The pieces of one constant-twist step of the relative pose (propagate_relative_state), shared by the
/// state, its Jacobians and the process noise so that each trigonometric value is computed once.
struct RelativeMotion {
  Se2ExpCoefficients c1, c2;  ///< of θ₁ = ω₁dt and θ₂ = ω₂dt
  Mat2 V1, V2;                ///< V(θ₁), V(θ₂)
  Mat2 R1t;                   ///< R(θ₁)ᵀ
  Mat2 R_psi;                 ///< R(ψ) at the start
  Mat2 R_end;                 ///< R(ψ⁺) = R(θ₁)ᵀ R(ψ) R(θ₂)
  Vec2 t1, t2;                ///< V(θ_i) v_i dt: the body displacements of exp(ξ_i dt)
  RelState x_end;             ///< x⁺
};

/// `self` and `other` are step_twist(u, dt) of the two robots' twists; R_psi = R(ψ) of x(2) (a caller that
/// carries it, the EKF, passes its own).
inline RelativeMotion relative_motion(const RelState& x, const Mat2& R_psi, const StepTwist& self,
                                      const StepTwist& other, double dt) {
  RelativeMotion m;
  const Twist2& u_self = self.u;
  const Twist2& u_other = other.u;
  const double th1 = u_self.omega * dt, th2 = u_other.omega * dt;
  m.c1 = self.c;
  m.c2 = other.c;
  m.V1 << m.c1.a, -m.c1.b, m.c1.b, m.c1.a;
  m.V2 << m.c2.a, -m.c2.b, m.c2.b, m.c2.a;
  m.R1t << m.c1.cos_th, m.c1.sin_th, -m.c1.sin_th, m.c1.cos_th;
  m.R_psi = R_psi;
  Mat2 R2;
  R2 << m.c2.cos_th, -m.c2.sin_th, m.c2.sin_th, m.c2.cos_th;
  m.R_end = m.R1t * m.R_psi * R2;
  m.t1 = m.V1 * (u_self.v * dt);
  m.t2 = m.V2 * (u_other.v * dt);
  m.x_end.head<2>() = m.R1t * (x.head<2>() + m.R_psi * m.t2 - m.t1);
  m.x_end(2) = wrap_angle(x(2) + th2 - th1);
  return m;
}
inline RelativeMotion relative_motion(const RelState& x, const StepTwist& self, const StepTwist& other, double dt) {
  return relative_motion(x, rotation(x(2)), self, other, dt);
}
inline RelativeMotion relative_motion(const RelState& x, const Twist2& u_self, const Twist2& u_other, double dt) {
  return relative_motion(x, step_twist(u_self, dt), step_twist(u_other, dt), dt);
}

inline void relative_motion_jacobians(const RelativeMotion& m, const Twist2& u_self, const Twist2& u_other, double dt,
                                      Mat3* J_xplus_x, Mat36* J_xplus_u) {
  if (J_xplus_x) {
    Mat3& J = *J_xplus_x;
    J.setZero();
    J.topLeftCorner<2, 2>() = m.R1t;
    J.block<2, 1>(0, 2) = m.R1t * m.R_psi * (unit_skew() * m.t2);
    J(2, 2) = 1.0;
  }
  if (J_xplus_u) {
    const Se2ExpCoefficientDerivatives d1 = se2_exp_coefficient_derivatives(u_self.omega * dt, m.c1);
    const Se2ExpCoefficientDerivatives d2 = se2_exp_coefficient_derivatives(u_other.omega * dt, m.c2);
    Mat2 dV1, dV2;
    dV1 << d1.da, -d1.db, d1.db, d1.da;
    dV2 << d2.da, -d2.db, d2.db, d2.da;
    const Mat2 R1tRpsi = m.R1t * m.R_psi;
    Mat36& J = *J_xplus_u;
    J.setZero();
    J.block<2, 2>(0, 0) = -dt * (m.R1t * m.V1);
    J.block<2, 1>(0, 2) = -dt * (unit_skew() * m.x_end.head<2>()) - (dt * dt) * (m.R1t * (dV1 * u_self.v));
    J.block<2, 2>(0, 3) = dt * (R1tRpsi * m.V2);
    J.block<2, 1>(0, 5) = (dt * dt) * (R1tRpsi * (dV2 * u_other.v));
    J(2, 2) = -dt;
    J(2, 5) = dt;
  }
}

}  // namespace detail

/// Exact relative motion over `dt` with both body twists held constant (3.4 integrated in closed form):
/// with T₁₂ the pose of robot 2 in frame 1, T₁₂(t + dt) = exp(−ξ₁dt) T₁₂(t) exp(ξ₂dt), i.e.
///     p⁺ = R(θ₁)ᵀ (p + R(ψ) V(θ₂) v₂ dt − V(θ₁) v₁ dt),   ψ⁺ = ψ + θ₂ − θ₁,   θ_i = ω_i dt,
/// with V(θ) of se2_exp_coefficients — the composition integrate_pose applies to each robot.
/// Steps compose exactly: propagating over dt₁ then dt₂ equals propagating over dt₁ + dt₂.
/// Optional Jacobians (output-then-input names):
///   J_xplus_x = ∂x⁺/∂x = [R(θ₁)ᵀ, R(θ₁)ᵀ R(ψ) [1]× V(θ₂) v₂ dt; 0, 1],
///   J_xplus_u = ∂x⁺/∂u with u = [v₁; ω₁; v₂; ω₂] (the order of J_relative_dynamics_w):
///     ∂p⁺/∂v₁ = −R(θ₁)ᵀ V(θ₁) dt,   ∂p⁺/∂ω₁ = −dt [1]× p⁺ − dt² R(θ₁)ᵀ V'(θ₁) v₁,
///     ∂p⁺/∂v₂ = R(θ₁)ᵀ R(ψ) V(θ₂) dt,   ∂p⁺/∂ω₂ = dt² R(θ₁)ᵀ R(ψ) V'(θ₂) v₂,   ∂ψ⁺/∂ω = [−dt, dt].
inline RelState propagate_relative_state(const RelState& x, const Twist2& u_self, const Twist2& u_other, double dt,
                                         Mat3* J_xplus_x = nullptr, Mat36* J_xplus_u = nullptr) {
  const detail::RelativeMotion m = detail::relative_motion(x, u_self, u_other, dt);
  detail::relative_motion_jacobians(m, u_self, u_other, dt, J_xplus_x, J_xplus_u);
  return m.x_end;
}

/// Power spectral densities of one robot's white velocity noise: ũ = u + w with E[w(t) w(s)ᵀ] =
/// diag(q_lin, q_lin, q_ang) δ(t − s). Per second: q_lin in (m/s)²·s = m²/s (the same along both body
/// axes), q_ang in (rad/s)²·s = rad²/s. Over a step of length Δt a velocity error of variance q/Δt
/// averaged over the step is what these densities give (EkfConfig::step_velocity_noise).
struct VelocityNoiseDensity {
  double linear = 0.0;   ///< q_lin, m²/s
  double angular = 0.0;  ///< q_ang, rad²/s
};

/// Q_c = diag(q_lin,1, q_lin,1, q_ang,1, q_lin,2, q_lin,2, q_ang,2) in the order of J_relative_dynamics_w.
inline Eigen::Matrix<double, 6, 1> velocity_noise_density_diagonal(const VelocityNoiseDensity& self,
                                                                   const VelocityNoiseDensity& other) {
  Eigen::Matrix<double, 6, 1> q;
  q << self.linear, self.linear, self.angular, other.linear, other.linear, other.angular;
  return q;
}

namespace detail {

/// S X Sᵀ with S = [1]_× (a quarter turn) for a symmetric 2×2 X.
inline Mat2 quarter_turn_congruence(const Mat2& X) {
  Mat2 Y;
  Y << X(1, 1), -X(0, 1), -X(1, 0), X(0, 0);
  return Y;
}

/// process_noise_covariance for a step already computed (its end state and R(ψ⁺)) and the arc moments z1, z2
/// of the two robots' twists over it (arc_moments).
inline Mat3 process_noise_covariance(const RelativeMotion& mo, const ArcMoments& z1, const ArcMoments& z2, double dt,
                                     const VelocityNoiseDensity& q_self, const VelocityNoiseDensity& q_other) {
  const Vec2 p = mo.x_end.head<2>();
  const Mat2& R = mo.R_end;
  const Mat2 S = unit_skew();
  // Robot 1's lever arm m(τ) = p' + z₁(τ): ∫ m = p'Δt + ∫z₁, ∫ m mᵀ = p'p'ᵀΔt + p'(∫z₁)ᵀ + (∫z₁)p'ᵀ + ∫z₁z₁ᵀ.
  const Vec2 m1 = p * dt + z1.first;
  const Mat2 M1 = p * p.transpose() * dt + p * z1.first.transpose() + z1.first * p.transpose() + z1.second;
  const Vec2 m2 = R * z2.first;
  const Mat2 M2 = R * z2.second * R.transpose();
  Mat3 Q;
  Q.topLeftCorner<2, 2>() = (q_self.linear + q_other.linear) * dt * Mat2::Identity() +
                            q_self.angular * quarter_turn_congruence(M1) +
                            q_other.angular * quarter_turn_congruence(M2);
  const Vec2 cross = q_self.angular * (S * m1) + q_other.angular * (S * m2);
  Q.block<2, 1>(0, 2) = cross;
  Q.block<1, 2>(2, 0) = cross.transpose();
  Q(2, 2) = (q_self.angular + q_other.angular) * dt;
  return Q;
}

/// The same from the twists, their arc moments computed here (θ coefficients those of the step).
inline Mat3 process_noise_covariance(const RelativeMotion& mo, const Twist2& u_self, const Twist2& u_other, double dt,
                                     const VelocityNoiseDensity& q_self, const VelocityNoiseDensity& q_other) {
  return process_noise_covariance(mo, arc_moments(u_self.v, u_self.omega * dt, mo.c1, dt),
                                  arc_moments(u_other.v, u_other.omega * dt, mo.c2, dt), dt, q_self, q_other);
}

}  // namespace detail

/// Process noise of white velocity noise (VelocityNoiseDensity) over a step of `dt` from `x` along the
/// constant-twist motion of propagate_relative_state:
///     Q_d = ∫₀^Δt Φ(Δt, s) G(s) Q_c G(s)ᵀ Φ(Δt, s)ᵀ ds,   G = J_relative_dynamics_w,
/// in closed form. Φ(Δt, s) G(s) is the response at the end of the step to a velocity impulse at s; with
/// τ = Δt − s, (p', ψ') = x⁺ and z_i(τ) robot i's displacement over the last τ in its end frame
/// (detail::arc_moments):
///   linear noise of either robot: an isotropic q_lin Δt I on p (rotations keep it isotropic);
///   robot 1's angular noise: [−[1]× (p' + z₁(τ)); −1] (robot 1's remaining path turns about its place at s);
///   robot 2's angular noise: [[1]× R(ψ') z₂(τ); 1] (robot 2's remaining path turns about its place at s).
/// Exact for the linearized error dynamics along the predicted motion (the EKF's one approximation), and
/// so consistent under splitting: Q_d over Δt₁ + Δt₂ = Φ₂ Q_d(Δt₁) Φ₂ᵀ + Q_d(Δt₂).
inline Mat3 process_noise_covariance(const RelState& x, const Twist2& u_self, const Twist2& u_other, double dt,
                                     const VelocityNoiseDensity& q_self, const VelocityNoiseDensity& q_other) {
  return detail::process_noise_covariance(detail::relative_motion(x, u_self, u_other, dt), u_self, u_other, dt, q_self,
                                          q_other);
}

/// The first-order form of the same integral, Q_d ≈ Δt G(x) Q_c G(x)ᵀ at the start of the step (the
/// continuous noise with the thesis's Euler prediction; error O(Δt²) per step).
inline Mat3 process_noise_covariance_first_order(const RelState& x_start, double dt, const VelocityNoiseDensity& q_self,
                                                 const VelocityNoiseDensity& q_other) {
  const Mat36 G = J_relative_dynamics_w(x_start);
  return dt * (G * velocity_noise_density_diagonal(q_self, q_other).asDiagonal() * G.transpose());
}

}  // namespace relsafe
