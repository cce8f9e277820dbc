#pragma once
/// @file se2.hpp
/// Planar kinematics of one omnidirectional robot, thesis (3.1)–(3.3).
///
/// Frames: `F_g` the fixed frame, `F_i` robot i's body frame. A pose is x_i^g = [p_i^g; ψ_i] and an
/// input u_i = [v_{i/g}^i; ω_{i/g}] is the body-frame linear velocity and the angular rate.
#include <Eigen/Core>
#include <bit>
#include <cmath>
#include <cstdint>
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

/// rotation(ψ) of the angle last asked for, recomputed only when the angle's bits change: the same bits as
/// rotation(ψ), without a sincos for a heading that stays put from one step to the next (a robot that does
/// not turn). Compared bit for bit, so that −0 and +0 (whose sines differ in sign) are told apart.
class RotationMemo {
 public:
  const Mat2& operator()(double psi) {
    const auto bits = std::bit_cast<std::uint64_t>(psi);
    if (!valid_ || bits != bits_) {
      bits_ = bits;
      valid_ = true;
      R_ = rotation(psi);
    }
    return R_;
  }

 private:
  std::uint64_t bits_ = 0;
  bool valid_ = false;
  Mat2 R_ = Mat2::Identity();
};

/// [1]_× = [0, −1; 1, 0], so that d/dψ R(ψ) = R(ψ) [1]_× and [ω]_× = ω [1]_× (§3.1).
inline Mat2 unit_skew() {
  Mat2 S;
  S << 0.0, -1.0, 1.0, 0.0;
  return S;
}

/// Wraps an angle to (−π, π].
/// Within (−3π, 3π), where the callers' angles are (a difference or sum of two wrapped angles), one
/// subtraction replaces std::fmod with the same bits: fmod(b, 2π) is b itself for |b| < 2π and b − 2π,
/// exact by Sterbenz's lemma, for 2π ≤ b < 4π.
inline double wrap_angle(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  double b = a + std::numbers::pi;
  if (b > -two_pi && b < 2.0 * two_pi) {
    if (b >= two_pi) b -= two_pi;
  } else {
    b = std::fmod(b, two_pi);
  }
  if (b <= 0.0) b += two_pi;
  return b - std::numbers::pi;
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

/// The coefficients of the SE(2) exponential of a constant twist held for a time with θ = ω·dt:
/// V(θ) = [a, −b; b, a], a = sin θ / θ, b = (1 − cos θ) / θ, maps the body velocity times dt to the
/// body-frame displacement of exp([v, ω] dt) (complex form: V(θ) = (e^{iθ} − 1)/(iθ)); sin θ and
/// cos θ come along for R(θ). Series below |θ| = 1e-6.
struct Se2ExpCoefficients {
  double a;       ///< sin θ / θ
  double b;       ///< (1 − cos θ) / θ
  double sin_th;  ///< sin θ
  double cos_th;  ///< cos θ (= 1 − 2 sin²(θ/2))
};

namespace detail {
/// The coefficients from s = sin(θ/2) and sin θ, for |θ| ≥ 1e-6: a = sin θ/θ, b = 2s²/θ (= (1 − cos θ)/θ
/// without the cancellation of 1 − cos θ for small θ), cos θ = 1 − 2s².
inline Se2ExpCoefficients se2_exp_coefficients_from(double th, double sin_half, double sin_full) {
  return {sin_full / th, 2.0 * sin_half * sin_half / th, sin_full, 1.0 - 2.0 * sin_half * sin_half};
}
inline Se2ExpCoefficients se2_exp_coefficients_series(double th) {
  return {1.0 - th * th / 6.0, th / 2.0 - th * th * th / 24.0, th - th * th * th / 6.0, 1.0 - th * th / 2.0};
}
}  // namespace detail

/// The plant's coefficients (integrate_pose): sin θ and sin(θ/2) from two calls.
inline Se2ExpCoefficients se2_exp_coefficients(double th) {
  if (std::abs(th) < 1e-6) return detail::se2_exp_coefficients_series(th);
  return detail::se2_exp_coefficients_from(th, std::sin(0.5 * th), std::sin(th));
}

/// The same coefficients from one sincos of θ/2 (sin θ = 2 sin(θ/2) cos(θ/2)): equal to
/// se2_exp_coefficients to a few ulps and one trigonometric call cheaper (the EKF's exact prediction).
inline Se2ExpCoefficients se2_exp_coefficients_half_angle(double th) {
  if (std::abs(th) < 1e-6) return detail::se2_exp_coefficients_series(th);
  const double s = std::sin(0.5 * th), c = std::cos(0.5 * th);
  return detail::se2_exp_coefficients_from(th, s, 2.0 * s * c);
}

/// da/dθ and db/dθ of se2_exp_coefficients: a' = (cos θ − a)/θ, b' = (sin θ − b)/θ, by their Taylor
/// series below |θ| = 0.5 (where the quotients cancel; truncation < 1e-17 relative).
struct Se2ExpCoefficientDerivatives {
  double da;  ///< d(sin θ/θ)/dθ
  double db;  ///< d((1 − cos θ)/θ)/dθ
};

inline Se2ExpCoefficientDerivatives se2_exp_coefficient_derivatives(double th, const Se2ExpCoefficients& c) {
  if (std::abs(th) >= 0.5) return {(c.cos_th - c.a) / th, (c.sin_th - c.b) / th};
  // a' = Σ_{k≥1} (−1)^k 2k θ^{2k−1}/(2k+1)!,  b' = Σ_{k≥0} (−1)^k (2k+1) θ^{2k}/(2k+2)!  (Horner in θ²).
  const double t = th * th;
  const double da =
      th *
      (-1.0 / 3.0 +
       t * (1.0 / 30.0 +
            t * (-1.0 / 840.0 +
                 t * (1.0 / 45360.0 + t * (-1.0 / 3991680.0 + t * (1.0 / 518918400.0 + t * (-1.0 / 93405312000.0)))))));
  const double db =
      0.5 + t * (-1.0 / 8.0 +
                 t * (1.0 / 144.0 +
                      t * (-1.0 / 5760.0 + t * (1.0 / 403200.0 + t * (-1.0 / 43545600.0 + t * (1.0 / 6706022400.0))))));
  return {da, db};
}

/// Exact integration of (3.1) over `dt` with the body twist held constant (zero-order hold):
/// the SE(2) exponential. The plant is always integrated exactly; the EKF's prediction is exact too
/// with EkfPrediction::exact_se2, one Euler step with the thesis's euler_thesis (§4.4).
/// @param v_world_extra a fixed-frame velocity added over the step (disturbance, §4.4.3).
/// @param R_psi rotation(x.psi), when the caller has it already (the same bits, one sincos less).
inline Pose2 integrate_pose(const Pose2& x, const Mat2& R_psi, const Twist2& u, double dt,
                            const Vec2& v_world_extra = Vec2::Zero()) {
  const double th = u.omega * dt;
  const Se2ExpCoefficients c = se2_exp_coefficients(th);
  Mat2 V;
  V << c.a, -c.b, c.b, c.a;
  Pose2 out;
  out.p = x.p + R_psi * (V * (u.v * dt)) + v_world_extra * dt;
  out.psi = wrap_angle(x.psi + th);
  return out;
}
inline Pose2 integrate_pose(const Pose2& x, const Twist2& u, double dt, const Vec2& v_world_extra = Vec2::Zero()) {
  return integrate_pose(x, rotation(x.psi), u, dt, v_world_extra);
}

/// The SE(2) logarithm over a step: the constant body twist that integrate_pose takes from `from` to
/// `to` in `dt` (θ = ψ_to − ψ_from wrapped, ω = θ/dt, v = V(θ)⁻¹ R(ψ_from)ᵀ (p_to − p_from)/dt) — the
/// odometry that reproduces two ground-truth poses (docs/bring-your-own-data.md). Precondition: dt > 0.
inline Twist2 twist_between(const Pose2& from, const Pose2& to, double dt) {
  const double th = wrap_angle(to.psi - from.psi);
  const Se2ExpCoefficients c = se2_exp_coefficients(th);
  Mat2 V_inv;  // V(θ) = [a, −b; b, a] is a scaled rotation: V⁻¹ = Vᵀ / (a² + b²)
  V_inv << c.a, c.b, -c.b, c.a;
  V_inv /= c.a * c.a + c.b * c.b;
  Twist2 u;
  u.v = V_inv * (rotation(from.psi).transpose() * (to.p - from.p)) / dt;
  u.omega = th / dt;
  return u;
}

}  // namespace relsafe
