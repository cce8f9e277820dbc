#pragma once
/// @file se2.hpp
/// Planar kinematics of one omnidirectional robot, thesis (3.1)–(3.3).
///
/// Frames: `F_g` the fixed frame, `F_i` robot i's body frame. A pose is x_i^g = [p_i^g; ψ_i] and an
/// input u_i = [v_{i/g}^i; ω_{i/g}] is the body-frame linear velocity and the angular rate.
#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace relsafe {

template <class T>
using Vec2T = Eigen::Matrix<T, 2, 1>;
template <class T>
using Mat2T = Eigen::Matrix<T, 2, 2>;
using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;

/// R(ψ) = [cos ψ, −sin ψ; sin ψ, cos ψ]: rotation from body frame to fixed frame, R_i^g (§3.1).
template <class T>
Mat2T<T> rotation(const T& psi) {
  using std::cos;
  using std::sin;
  const T c = cos(psi), s = sin(psi);
  Mat2T<T> R;
  R << c, -s, s, c;
  return R;
}

/// [1]_× = [0, −1; 1, 0], so that d/dψ R(ψ) = R(ψ) [1]_× and [ω]_× = ω [1]_× (§3.1).
inline Mat2 unit_skew() {
  Mat2 S;
  S << 0.0, -1.0, 1.0, 0.0;
  return S;
}

/// Wraps an angle to (−π, π].
inline double wrap_angle(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, two_pi);
  if (a <= 0.0) a += two_pi;
  return a - std::numbers::pi;
}

/// Pose of a robot in the fixed frame: x_i^g = [p_i^g; ψ_i].
struct Pose2 {
  Vec2 p = Vec2::Zero();
  double psi = 0.0;
};

/// Body twist of a robot: u_i = [v_{i/g}^i; ω_{i/g}].
struct Twist2 {
  Vec2 v = Vec2::Zero();
  double omega = 0.0;
};

/// ẋ_i^g = g(ψ_i) u_i with g(ψ) = blkdiag(R_i^g, 1), (3.2)–(3.3).
inline Vec3 pose_rate(const Pose2& x, const Twist2& u) {
  Vec3 r;
  r.head<2>() = rotation(x.psi) * u.v;
  r(2) = u.omega;
  return r;
}

/// Exact integration of (3.1) over `dt` with the body twist held constant (zero-order hold):
/// the SE(2) exponential. The plant is integrated exactly; only the EKF uses Euler steps (§4.4).
/// @param v_world_extra a fixed-frame velocity added over the step (disturbance, §4.4.3).
inline Pose2 integrate_pose(const Pose2& x, const Twist2& u, double dt, const Vec2& v_world_extra = Vec2::Zero()) {
  const double th = u.omega * dt;
  // V(θ) maps the body velocity to the body-frame displacement of exp([v, ω] dt).
  double a, b;  // sin(θ)/θ and (1 − cos θ)/θ, with series near 0
  if (std::abs(th) < 1e-6) {
    a = 1.0 - th * th / 6.0;
    b = th / 2.0 - th * th * th / 24.0;
  } else {
    const double s = std::sin(0.5 * th);
    a = std::sin(th) / th;
    b = 2.0 * s * s / th;  // = (1 − cos θ)/θ without the cancellation of 1 − cos θ for small θ
  }
  Mat2 V;
  V << a, -b, b, a;
  Pose2 out;
  out.p = x.p + rotation(x.psi) * (V * (u.v * dt)) + v_world_extra * dt;
  out.psi = wrap_angle(x.psi + th);
  return out;
}

}  // namespace relsafe
