#pragma once
/// @file controllers.hpp
/// Nominal (reference) controllers whose output the safety filter corrects:
/// the proportional controller (4.25), circular trajectory tracking (§5.2) and the
/// passivity-based flocking controller (3.10)–(3.11). All saturate to the input limits.
#include "relsafe/core/relative_dynamics.hpp"
#include "relsafe/core/safety_filter.hpp"

namespace relsafe {

/// Admissible inputs: U_ad for the body-frame linear velocity and an interval for ω.
struct InputLimits {
  VelocityBox v{};
  double omega_lo = -0.15;
  double omega_hi = 0.15;
  Twist2 saturate(const Twist2& u) const { return {v.clip(u.v), std::clamp(u.omega, omega_lo, omega_hi)}; }
};

enum class ControllerKind { proportional, circle, flocking };

struct ControllerConfig {
  ControllerKind kind = ControllerKind::proportional;
  Vec3 Kp = Vec3::Constant(0.05);  ///< diagonal of K_p in (4.25) (§4.4: 0.05)
  // circle tracking (§5.2): p_ref(t) = center + radius·[cos θ(t), sin θ(t)], θ(t) = θ_0 + s·rate·t
  Vec2 circle_center = Vec2::Zero();
  double circle_radius = 2.0;
  double circle_rate = 0.1;  ///< rad/s
  double k_sync = 1.0;       ///< gain on the synchronisation term of (3.10)
};

/// What one robot is asked to do: a goal pose (proportional, flocking) or a phase and direction on
/// the circle (circle tracking).
struct RobotTask {
  Pose2 goal{};
  double circle_phase = 0.0;      ///< θ_0
  double circle_direction = 1.0;  ///< s = ±1
};

/// Reference point and its time derivative on the circle at time t.
void circle_reference(const ControllerConfig& cfg, const RobotTask& task, double t, Vec2& p_ref, Vec2& v_ref);

/// (4.25): u = blkdiag(R_g^i, 1) K_p [p_ref − p; ψ_ref − ψ], saturated.
Twist2 proportional_control(const ControllerConfig& cfg, const Pose2& goal, const Pose2& own, const InputLimits& lim);
/// The same with R_g^i = rotation(own.psi)ᵀ given (a caller that has it: the same bits, one sincos less);
/// so for the controllers below.
Twist2 proportional_control(const ControllerConfig& cfg, const Pose2& goal, const Pose2& own, const Mat2& R_own_t,
                            const InputLimits& lim);

/// Circle tracking: body-frame [ṗ_ref + K_p (p_ref − p)] with heading held by K_p, saturated.
Twist2 circle_tracking_control(const ControllerConfig& cfg, const RobotTask& task, double t, const Pose2& own,
                               const InputLimits& lim);
Twist2 circle_tracking_control(const ControllerConfig& cfg, const RobotTask& task, double t, const Pose2& own,
                               const Mat2& R_own_t, const InputLimits& lim);

/// (3.10): u = k_sync [p̂_12^1; sin ψ̂_12] + blkdiag(R̂_g^1, 1)[v_d(p̂_1^g); 0], with v_d the proportional
/// velocity K_p (p_goal − p̂_1^g) in the fixed frame; saturated.
Twist2 flocking_control(const ControllerConfig& cfg, const Pose2& goal, const Pose2& own, const RelState& rel_hat,
                        const InputLimits& lim);
Twist2 flocking_control(const ControllerConfig& cfg, const Pose2& goal, const Pose2& own, const Mat2& R_own_t,
                        const RelState& rel_hat, const InputLimits& lim);

/// Dispatches on cfg.kind.
Twist2 nominal_control(const ControllerConfig& cfg, const RobotTask& task, double t, const Pose2& own,
                       const RelState& rel_hat, const InputLimits& lim);
/// The same with R_own_t = rotation(own.psi)ᵀ given.
Twist2 nominal_control(const ControllerConfig& cfg, const RobotTask& task, double t, const Pose2& own,
                       const Mat2& R_own_t, const RelState& rel_hat, const InputLimits& lim);

}  // namespace relsafe
