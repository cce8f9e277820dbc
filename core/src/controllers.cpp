#include "relsafe/core/controllers.hpp"

namespace relsafe {

void circle_reference(const ControllerConfig& cfg, const RobotTask& task, double t, Vec2& p_ref, Vec2& v_ref) {
  const double rate = task.circle_direction * cfg.circle_rate;
  const double th = task.circle_phase + rate * t;
  p_ref = cfg.circle_center + cfg.circle_radius * Vec2(std::cos(th), std::sin(th));
  v_ref = cfg.circle_radius * rate * Vec2(-std::sin(th), std::cos(th));
}

Twist2 proportional_control(const ControllerConfig& cfg, const Pose2& goal, const Pose2& own, const InputLimits& lim) {
  return proportional_control(cfg, goal, own, rotation(own.psi).transpose(), lim);
}

Twist2 proportional_control(const ControllerConfig& cfg, const Pose2& goal, const Pose2& own, const Mat2& R_own_t,
                            const InputLimits& lim) {
  Twist2 u;
  const Vec2 v_world = cfg.Kp.head<2>().cwiseProduct(goal.p - own.p);
  u.v = R_own_t * v_world;  // R_g^i = (R_i^g)ᵀ
  u.omega = cfg.Kp(2) * wrap_angle(goal.psi - own.psi);
  return lim.saturate(u);
}

Twist2 circle_tracking_control(const ControllerConfig& cfg, const RobotTask& task, double t, const Pose2& own,
                               const InputLimits& lim) {
  return circle_tracking_control(cfg, task, t, own, rotation(own.psi).transpose(), lim);
}

Twist2 circle_tracking_control(const ControllerConfig& cfg, const RobotTask& task, double t, const Pose2& own,
                               const Mat2& R_own_t, const InputLimits& lim) {
  Vec2 p_ref, v_ff;
  circle_reference(cfg, task, t, p_ref, v_ff);
  Twist2 u;
  const Vec2 v_world = v_ff + cfg.Kp.head<2>().cwiseProduct(p_ref - own.p);
  u.v = R_own_t * v_world;
  u.omega = cfg.Kp(2) * wrap_angle(task.goal.psi - own.psi);
  return lim.saturate(u);
}

Twist2 flocking_control(const ControllerConfig& cfg, const Pose2& goal, const Pose2& own, const RelState& rel_hat,
                        const InputLimits& lim) {
  return flocking_control(cfg, goal, own, rotation(own.psi).transpose(), rel_hat, lim);
}

Twist2 flocking_control(const ControllerConfig& cfg, const Pose2& goal, const Pose2& own, const Mat2& R_own_t,
                        const RelState& rel_hat, const InputLimits& lim) {
  Twist2 u;
  const Vec2 v_d = cfg.Kp.head<2>().cwiseProduct(goal.p - own.p);
  u.v = cfg.k_sync * rel_hat.head<2>() + R_own_t * v_d;
  u.omega = cfg.k_sync * std::sin(rel_hat(2));
  return lim.saturate(u);
}

Twist2 nominal_control(const ControllerConfig& cfg, const RobotTask& task, double t, const Pose2& own,
                       const RelState& rel_hat, const InputLimits& lim) {
  return nominal_control(cfg, task, t, own, rotation(own.psi).transpose(), rel_hat, lim);
}

Twist2 nominal_control(const ControllerConfig& cfg, const RobotTask& task, double t, const Pose2& own,
                       const Mat2& R_own_t, const RelState& rel_hat, const InputLimits& lim) {
  switch (cfg.kind) {
    case ControllerKind::circle: return circle_tracking_control(cfg, task, t, own, R_own_t, lim);
    case ControllerKind::flocking: return flocking_control(cfg, task.goal, own, R_own_t, rel_hat, lim);
    case ControllerKind::proportional: break;
  }
  return proportional_control(cfg, task.goal, own, R_own_t, lim);
}

}  // namespace relsafe
