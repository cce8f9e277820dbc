#pragma once
/// @file unicycle.hpp
/// Differential-drive (unicycle) robots behind the holonomic safety filter, by the near-identity point
/// offset that Robotarium users know (its si_to_uni mapping). See docs/theory.md ("Unicycle robots").
///
/// A unicycle at pose (p, ψ) takes u = (v, ω): forward speed and yaw rate (its body velocity is (v, 0)).
/// The point q = p + l (cos ψ, sin ψ), a distance l > 0 ahead of the wheel axis, moves with
///   q̇ = J(ψ) [v; ω],   J(ψ) = [cos ψ  −l sin ψ;  sin ψ  l cos ψ] = R(ψ) diag(1, l),   det J = l ≠ 0,
/// so every velocity of q is realised by exactly one input, [v; ω] = J(ψ)⁻¹ q̇ (si_to_uni):
///   v = cos ψ q̇_x + sin ψ q̇_y,   ω = (−sin ψ q̇_x + cos ψ q̇_y) / l.
/// In the robot's own frame the map is diagonal: q̇ᵇ = R(ψ)ᵀ q̇ = (v, l ω). Hence:
///  - the filter runs on q as on a holonomic robot (its body-frame velocity is the filtered v), and
///  - the unicycle's limits |v| ≤ v_max, |ω| ≤ ω_max are exactly the box
///    U_ad = [−v_max, v_max] × [−l ω_max, l ω_max] of q̇ᵇ (unicycle_velocity_box): the safety QP already
///    enforces them, so nothing is saturated after the filter and its guarantee is kept.
///
/// Safety radius: the barrier protects the offset points, ‖q_i − q_j‖ ≥ 2R. As ‖p_i − q_i‖ = l,
/// ‖p_i − p_j‖ ≥ ‖q_i − q_j‖ − 2l: robots of radius ρ stay disjoint when R = ρ + l (inflated_safety_radius).
/// The estimates the filter needs are those of the other robot's offset point in this robot's offset
/// frame (offset_relative_position of the relative pose). The yaw rate is that of the body; the small l
/// that keeps the inflation small makes ω = q̇ᵇ_y / l large: l trades the radius against the turn rate.
#include <algorithm>

#include "relsafe/core/contracts.hpp"
#include "relsafe/core/controllers.hpp"
#include "relsafe/core/relative_dynamics.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/core/se2.hpp"

namespace relsafe {

/// Forward speed and yaw rate of a unicycle.
struct UnicycleInput {
  double v = 0.0;
  double omega = 0.0;
  Twist2 twist() const { return Twist2{Vec2(v, 0.0), omega}; }
};

/// q = p + l (cos ψ, sin ψ).
inline Vec2 offset_point(const Pose2& x, double l) { return x.p + l * Vec2(std::cos(x.psi), std::sin(x.psi)); }

/// J(ψ) = ∂q̇/∂(v, ω) = R(ψ) diag(1, l).
inline Mat2 J_offset_rate_input(double psi, double l) {
  const double c = std::cos(psi), s = std::sin(psi);
  Mat2 J;
  J << c, -l * s, s, l * c;
  return J;
}

/// The input whose offset point moves with the world-frame velocity q̇ (Robotarium's si_to_uni).
inline UnicycleInput si_to_uni(const Vec2& q_dot, double psi, double l) {
  RELSAFE_ASSERT(l > 0.0);
  const double c = std::cos(psi), s = std::sin(psi);
  return {c * q_dot.x() + s * q_dot.y(), (-s * q_dot.x() + c * q_dot.y()) / l};
}

/// q̇ = J(ψ) [v; ω] (the inverse of si_to_uni).
inline Vec2 uni_to_si(const UnicycleInput& u, double psi, double l) {
  const double c = std::cos(psi), s = std::sin(psi);
  return Vec2(c * u.v - l * s * u.omega, s * u.v + l * c * u.omega);
}

/// The same maps in the robot's frame, where the filter works: q̇ᵇ = (v, l ω).
inline UnicycleInput body_si_to_uni(const Vec2& q_dot_body, double l) {
  RELSAFE_ASSERT(l > 0.0);
  return {q_dot_body.x(), q_dot_body.y() / l};
}
inline Vec2 uni_to_body_si(const UnicycleInput& u, double l) { return Vec2(u.v, l * u.omega); }

/// The box of body-frame offset-point velocities that |v| ≤ v_max, |ω| ≤ ω_max allow (file comment).
inline VelocityBox unicycle_velocity_box(double v_max, double omega_max, double l) {
  return VelocityBox{Vec2(-v_max, -l * omega_max), Vec2(v_max, l * omega_max)};
}
/// The same from a parameter set's limits: v_max and ω_max the smaller magnitude of each interval.
inline double unicycle_speed_limit(const InputLimits& lim) { return std::min(-lim.v.lo.x(), lim.v.hi.x()); }
inline double unicycle_turn_rate_limit(const InputLimits& lim) { return std::min(-lim.omega_lo, lim.omega_hi); }
inline VelocityBox unicycle_velocity_box(const InputLimits& lim, double l) {
  return unicycle_velocity_box(unicycle_speed_limit(lim), unicycle_turn_rate_limit(lim), l);
}

/// The radius the barrier must use for robots of radius ρ with offset l: R = ρ + l.
inline double inflated_safety_radius(double robot_radius, double l) { return robot_radius + l; }

/// Offset point of robot 2 relative to robot 1's offset point, in frame 1, from the relative pose
/// x = [p₁₂¹; ψ₁₂]: q₁₂¹ = p₁₂¹ + l R(ψ₁₂) e₁ − l e₁.
inline Vec2 offset_relative_position(const RelState& x, double l) {
  return x.head<2>() + l * Vec2(std::cos(x(2)) - 1.0, std::sin(x(2)));
}

/// The same for offsets l_self (robot 1) and l_other (robot 2) that differ (0 for a holonomic robot):
/// q₁₂¹ = p₁₂¹ + l_other R(ψ₁₂) e₁ − l_self e₁.
inline Vec2 offset_relative_position(const RelState& x, double l_self, double l_other) {
  if (l_self == l_other) return offset_relative_position(x, l_self);
  return x.head<2>() + Vec2(l_other * std::cos(x(2)) - l_self, l_other * std::sin(x(2)));
}

}  // namespace relsafe
