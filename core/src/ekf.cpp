#include "relsafe/core/ekf.hpp"

#include "ekf_joint.hpp"
#include "relsafe/core/ldlt3.hpp"

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <stdexcept>

// Complete unrolling of the short fixed-count loops of the sequential update.
#if defined(__GNUC__)
#define RELSAFE_UNROLL _Pragma("GCC unroll 4")
#else
#define RELSAFE_UNROLL
#endif

namespace relsafe {
namespace {
void symmetrize(Mat3& P) { P = 0.5 * (P + P.transpose()).eval(); }

/// Φ P Φᵀ for a transition Φ = [M, c; 0, 0, 1] (both predictions' ∂x⁺/∂x have this form), P symmetric:
/// with P = [A, b; bᵀ, σ] and w = M b, Φ P Φᵀ = [M A Mᵀ + c wᵀ + w cᵀ + σ ccᵀ, w + σc; ·, σ], built symmetric.
Mat3 transition_congruence(const Mat3& Phi, const Mat3& P) {
  const double m00 = Phi(0, 0), m01 = Phi(0, 1), m10 = Phi(1, 0), m11 = Phi(1, 1), c0 = Phi(0, 2), c1 = Phi(1, 2);
  const double a00 = P(0, 0), a01 = P(0, 1), a11 = P(1, 1), b0 = P(0, 2), b1 = P(1, 2), sg = P(2, 2);
  const double w0 = m00 * b0 + m01 * b1, w1 = m10 * b0 + m11 * b1;
  const double ma00 = m00 * a00 + m01 * a01, ma01 = m00 * a01 + m01 * a11;  // rows of M A
  const double ma10 = m10 * a00 + m11 * a01, ma11 = m10 * a01 + m11 * a11;
  Mat3 Q;
  Q(0, 0) = ma00 * m00 + ma01 * m01 + 2.0 * c0 * w0 + sg * c0 * c0;
  Q(1, 1) = ma10 * m10 + ma11 * m11 + 2.0 * c1 * w1 + sg * c1 * c1;
  Q(0, 1) = Q(1, 0) = ma00 * m10 + ma01 * m11 + c0 * w1 + w0 * c1 + sg * c0 * c1;
  Q(0, 2) = Q(2, 0) = w0 + sg * c0;
  Q(1, 2) = Q(2, 1) = w1 + sg * c1;
  Q(2, 2) = sg;
  return Q;
}

/// R(ψ + δ) from R = R(ψ) (up to rounding) and an update's heading correction δ: the first column of R R(δ)
/// by angle addition, sin δ and cos δ by their Taylor series for |δ| ≤ 1/4 (the first omitted terms are
/// below 1e-17), else by std::sin and std::cos, then scaled back to c² + s² = 1 (one Newton step of 1/√·),
/// so that carrying R over many updates does not accumulate rounding in its norm.
Mat2 rotated_by(const Mat2& R, double delta) {
  double s, c;
  if (std::abs(delta) <= 0.25) {
    const double t = delta * delta;
    s = delta * (1.0 + t * (-1.0 / 6.0 +
                            t * (1.0 / 120.0 + t * (-1.0 / 5040.0 + t * (1.0 / 362880.0 + t * (-1.0 / 39916800.0))))));
    c = 1.0 +
        t * (-0.5 + t * (1.0 / 24.0 +
                         t * (-1.0 / 720.0 + t * (1.0 / 40320.0 + t * (-1.0 / 3628800.0 + t * (1.0 / 479001600.0))))));
  } else {
    s = std::sin(delta);
    c = std::cos(delta);
  }
  double cos_new = R(0, 0) * c - R(1, 0) * s, sin_new = R(1, 0) * c + R(0, 0) * s;
  const double scale = 1.5 - 0.5 * (cos_new * cos_new + sin_new * sin_new);
  cos_new *= scale;
  sin_new *= scale;
  Mat2 out;
  out << cos_new, -sin_new, sin_new, cos_new;
  return out;
}

bool is_usable(const RangeVector& d, const RangeMask& valid, int k) {
  return (valid.size() == 0 || valid(k)) && std::isfinite(d(k));
}

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

/// Scalar updates, one range at a time, of the deviation δ from the linearization point x̌ (all rows and
/// innovations are evaluated at x̌, so the result is the joint update's): for a row h, innovation ν and
/// variance r, with g = Ph and s = hᵀg + r, the gain is k = g/s, δ += k(ν − hᵀδ) and, in Joseph form,
/// P ← (I − khᵀ) P (I − khᵀ)ᵀ + r kkᵀ, which for any gain k equals P − kgᵀ − gkᵀ + s kkᵀ = P − kuᵀ − ukᵀ
/// with u = g − ½ s k: evaluated on the upper triangle and mirrored, 2 multiply–adds an entry, symmetric
/// by construction, and still of second order in an error of k (the Joseph form's property). N = 4 carries the common-mode error c ~ N(0, σ_c²) as a fourth state whose row entry
/// is 1 (d_k = h_k(x) + c + ε_k): the x-block of the result is the joint update with V = diag(r) + σ_c² 11ᵀ,
/// and c is then marginalized (dropped). The chain rule of the Gaussian innovation density gives
/// νᵀS⁻¹ν = Σ e²/s and log det S = Σ log s.
template <int N>
struct SequentialUpdate {
  using Lanes = Eigen::Array2d;
  // Plain arrays and fully unrolled loops of compile-time length, kept in registers (Eigen's 3-vectors
  // mix 2-wide packets and scalars here and went through the stack: 2× slower).
  double P[N][N];
  double delta[N] = {};
  double nis = 0.0;
  double log_det = 0.0;
  double det_block = 1.0;  // product of the last few s (one log per 8 ranges)
  int in_block = 0;
  int used = 0;

  void add(const std::array<double, N>& h, double nu, double r) {
    double g[N], k[N];
    double s = r, hd = 0.0;
    RELSAFE_UNROLL for (int i = 0; i < N; ++i) {
      double gi = 0.0;
      RELSAFE_UNROLL for (int j = 0; j < N; ++j) gi += P[i][j] * h[j];
      g[i] = gi;
    }
    RELSAFE_UNROLL for (int i = 0; i < N; ++i) {
      s += h[i] * g[i];
      hd += h[i] * delta[i];
    }
    if (!(s > 0.0)) return;  // a zero row with zero variance carries nothing
    const double inv_s = 1.0 / s, e = nu - hd, half_s = 0.5 * s;
    double u[N];
    RELSAFE_UNROLL for (int i = 0; i < N; ++i) {
      k[i] = g[i] * inv_s;
      u[i] = g[i] - half_s * k[i];
      delta[i] += k[i] * e;
    }
    RELSAFE_UNROLL for (int i = 0; i < N; ++i) {
      RELSAFE_UNROLL for (int j = i; j < N; ++j) P[i][j] -= k[i] * u[j] + u[i] * k[j];
      RELSAFE_UNROLL for (int j = 0; j < i; ++j) P[i][j] = P[j][i];
    }
    nis += e * e * inv_s;
    det_block *= s;
    if (++in_block >= 8) flush();
    ++used;
  }
  /// Two ranges at once (the same posterior as two calls of add, in exact arithmetic): with G = PHᵀ (N×2)
  /// and the 2×2 S = HG + diag(r) inverted in closed form, K = GS⁻¹ and the Joseph form
  /// (I − KH)P(I − KH)ᵀ + K diag(r) Kᵀ = P − KUᵀ − UKᵀ, U = G − ½KS, on the upper triangle.
  /// Half the dependency chain of two scalar updates (one division, one pass over P). Row i of G, K and U
  /// is held as two lanes, [column 0, column 1] (Lanes: one 2-wide SIMD register); each lane computes
  /// exactly the scalar expression of its column, so the bits are those of the scalar code.
  void add_pair(const std::array<double, N>& h0, const std::array<double, N>& h1, double nu0, double nu1, double r0,
                double r1) {
    Lanes h[N], g[N];  // h[j] = [h0_j, h1_j]; g[i] = [g0_i, g1_i] = Σ_j P_ij h[j]
    RELSAFE_UNROLL for (int j = 0; j < N; ++j) h[j] = Lanes(h0[j], h1[j]);
    RELSAFE_UNROLL for (int i = 0; i < N; ++i) {
      Lanes acc = Lanes::Zero();
      RELSAFE_UNROLL for (int j = 0; j < N; ++j) acc += P[i][j] * h[j];
      g[i] = acc;
    }
    Lanes s_diag(r0, r1), hd = Lanes::Zero();  // [s00, s11] = r + [h0ᵀg0, h1ᵀg1], [h0ᵀδ, h1ᵀδ]
    double s01 = 0.0;
    RELSAFE_UNROLL for (int i = 0; i < N; ++i) {
      s_diag += h[i] * g[i];
      s01 += h0[i] * g[i](1);
      hd += h[i] * delta[i];
    }
    const double s00 = s_diag(0), s11 = s_diag(1);
    const double det = s00 * s11 - s01 * s01;
    if (!(det > 0.0) || !(s00 > 0.0)) {  // degenerate pair (zero rows without variance): one at a time
      add(h0, nu0, r0);
      add(h1, nu1, r1);
      return;
    }
    const double inv_det = 1.0 / det;
    const double i00 = s11 * inv_det, i01 = -s01 * inv_det, i11 = s00 * inv_det;  // S⁻¹
    const Lanes e = Lanes(nu0, nu1) - hd;
    const Lanes S_inv_row0(i00, i01), S_inv_row1(i01, i11), S_row0(s00, s01), S_row1(s01, s11);
    Lanes k[N], u[N];
    RELSAFE_UNROLL for (int i = 0; i < N; ++i) {
      const double g0 = g[i](0), g1 = g[i](1);
      k[i] = g0 * S_inv_row0 + g1 * S_inv_row1;  // K = G S⁻¹
      const double k0 = k[i](0), k1 = k[i](1);
      u[i] = g[i] - 0.5 * (k0 * S_row0 + k1 * S_row1);  // U = G − ½KS
      const Lanes ke = k[i] * e;
      delta[i] += ke(0) + ke(1);
    }
    RELSAFE_UNROLL for (int i = 0; i < N; ++i) {
      RELSAFE_UNROLL for (int j = i; j < N; ++j) {
        const Lanes ku = k[i] * u[j], uk = u[i] * k[j];
        P[i][j] -= (ku(0) + ku(1)) + (uk(0) + uk(1));
      }
      RELSAFE_UNROLL for (int j = 0; j < i; ++j) P[i][j] = P[j][i];
    }
    const double e0 = e(0), e1 = e(1);
    nis += e0 * e0 * i00 + 2.0 * e0 * e1 * i01 + e1 * e1 * i11;
    det_block *= det;
    in_block += 2;
    if (in_block >= 8) flush();
    used += 2;
  }
  void flush() {
    log_det += std::log(det_block);
    det_block = 1.0;
    in_block = 0;
  }
};

}  // namespace

Mat6 EkfConfig::step_velocity_noise(double Ts) const {
  if (process_noise == ProcessNoise::per_step) return Q;
  return (velocity_noise_density_diagonal(noise_density[0], noise_density[1]) / Ts).asDiagonal();
}

EkfConfig EkfConfig::swapped(const TagLayout& layout) const {
  EkfConfig c = *this;
  c.noise_density = {noise_density[1], noise_density[0]};
  // Q in the order [w_self; w_other]: swap the two 3×3 blocks.
  c.Q.topLeftCorner<3, 3>() = Q.bottomRightCorner<3, 3>();
  c.Q.bottomRightCorner<3, 3>() = Q.topLeftCorner<3, 3>();
  c.Q.topRightCorner<3, 3>() = Q.bottomLeftCorner<3, 3>();
  c.Q.bottomLeftCorner<3, 3>() = Q.topRightCorner<3, 3>();
  c.pair_variance = swap_pair_order(pair_variance, layout);
  c.bias = bias.swapped(layout);
  return c;
}

RelativeEkf::RelativeEkf(const TagLayout& layout, const EkfConfig& cfg, const RelState& x0, const Mat3& P0)
    : layout_(layout), cfg_(cfg), x_(x0), P_(P0) {
  const int nr = layout_.num_ranges();
  require(cfg_.range_variance >= 0.0 && std::isfinite(cfg_.range_variance), "EkfConfig: range_variance must be >= 0");
  require(cfg_.pair_variance.size() == 0 || cfg_.pair_variance.size() == nr,
          "EkfConfig: pair_variance needs one variance per range pair (or none)");
  require(cfg_.pair_variance.size() == 0 || (cfg_.pair_variance.array() > 0.0).all(),
          "EkfConfig: pair variances must be > 0");
  require(cfg_.common_mode_variance >= 0.0 && std::isfinite(cfg_.common_mode_variance),
          "EkfConfig: common_mode_variance must be >= 0");
  if (const char* e = cfg_.bias.check(nr)) throw std::invalid_argument(e);
  for (const VelocityNoiseDensity& q : cfg_.noise_density)
    require(q.linear >= 0.0 && q.angular >= 0.0, "EkfConfig: noise densities must be >= 0");
  x_(2) = wrap_angle(x_(2));
  symmetrize(P_);
}

void RelativeEkf::predict(const Twist2& u_self_meas, const Twist2& u_other_meas, double Ts) {
  if (cfg_.prediction == EkfPrediction::euler_thesis) {
    predict(StepTwist{u_self_meas}, StepTwist{u_other_meas}, Ts);
  } else {
    const bool arc = cfg_.process_noise == ProcessNoise::continuous;
    predict(step_twist(u_self_meas, Ts, arc), step_twist(u_other_meas, Ts, arc), Ts);
  }
}

void RelativeEkf::predict(const StepTwist& self_meas, const StepTwist& other_meas, double Ts) {
  const Twist2& u_self_meas = self_meas.u;
  const Twist2& u_other_meas = other_meas.u;
  const bool euler = cfg_.prediction == EkfPrediction::euler_thesis;
  const bool R_carried = R_valid_;  // R_ = R(ψ̂) up to rounding: the last prediction's, carried through the updates
  R_valid_ = true;                  // R(ψ̂⁺) for the update, the gate and the innovation
  R_is_heading_ = euler;
  if (euler && cfg_.process_noise == ProcessNoise::per_step) {  // the thesis's (4.29), as it has always been computed
    const Mat2 R_k = rotation(x_(2));                           // R(ψ̂_k), one sincos for the three
    const Mat3 A = discrete_transition_jacobian(R_k, u_self_meas, u_other_meas, Ts);  // (4.26)
    const Mat36 B = discrete_noise_jacobian(x_, R_k, Ts);                             // (4.27)
    x_ += Ts * relative_dynamics(x_, R_k, u_self_meas, u_other_meas);                 // (4.29) x̂_{k+1/k}
    x_(2) = wrap_angle(x_(2));
    R_ = rotation(x_(2));
    P_ = A * P_ * A.transpose() + B * cfg_.Q * B.transpose();  // (4.29) P̂_{k+1/k}
    symmetrize(P_);
    return;
  }
  Mat3 Phi, Qd;
  if (euler) {  // Euler step with the first-order discretization of the continuous noise
    const Mat2 R_k = rotation(x_(2));
    Phi = discrete_transition_jacobian(R_k, u_self_meas, u_other_meas, Ts);
    Qd = process_noise_covariance_first_order(x_, Ts, cfg_.noise_density[0], cfg_.noise_density[1]);
    x_ += Ts * relative_dynamics(x_, R_k, u_self_meas, u_other_meas);
    x_(2) = wrap_angle(x_(2));
    R_ = rotation(x_(2));
  } else {  // exact constant-twist motion
    const detail::RelativeMotion mo =
        detail::relative_motion(x_, R_carried ? R_ : rotation(x_(2)), self_meas, other_meas, Ts);
    if (cfg_.process_noise == ProcessNoise::per_step) {
      Mat36 Ju;  // the velocity error of the step held over it: δx⁺ = (∂x⁺/∂u) w
      detail::relative_motion_jacobians(mo, u_self_meas, u_other_meas, Ts, &Phi, &Ju);
      Qd = Ju * cfg_.Q * Ju.transpose();
    } else {
      detail::relative_motion_jacobians(mo, u_self_meas, u_other_meas, Ts, &Phi, nullptr);
      // Each robot's arc moments: computed once per robot and step by a caller that shares them.
      const auto arc = [Ts](const StepTwist& s) {
        return s.has_arc ? s.arc : detail::arc_moments(s.u.v, s.u.omega * Ts, s.c, Ts);
      };
      Qd = detail::process_noise_covariance(mo, arc(self_meas), arc(other_meas), Ts, cfg_.noise_density[0],
                                            cfg_.noise_density[1]);
    }
    x_ = mo.x_end;
    R_ = mo.R_end;
  }
  P_ = transition_congruence(Phi, P_) + Qd;
  symmetrize(P_);  // Qd's products are symmetric up to rounding
}

EkfUpdateInfo RelativeEkf::update(const RangeVector& d, const RangeMask& valid) {
  return cfg_.update == EkfUpdate::joint ? update_joint(d, valid, nullptr) : update_sequential(d, valid, nullptr);
}

EkfUpdateInfo RelativeEkf::update(const RangeVector& d, const RangeMask& valid, const RangeVector& row_variance) {
  if (row_variance.size() != layout_.num_ranges())
    throw std::invalid_argument("RelativeEkf::update: row_variance needs one variance per range pair");
  return cfg_.update == EkfUpdate::joint ? update_joint(d, valid, &row_variance)
                                         : update_sequential(d, valid, &row_variance);
}

EkfUpdateInfo RelativeEkf::update_joint(const RangeVector& d, const RangeMask& valid, const RangeVector* row_variance) {
  const int nr = layout_.num_ranges();
  RangeVector d_pred;
  RangeJacobian H_full;
  ranges_and_jacobian(x_.head<2>(), rotation_of_state(), layout_, d_pred, H_full);  // (4.28) at x̂_{k+1/k}
  cfg_.bias.apply(d_pred, H_full);
  detail::JointRows rows;
  rows.H.resize(nr, 3);
  rows.nu.resize(nr);
  rows.r.resize(nr);
  int m = 0;
  for (int k = 0; k < nr; ++k) {
    if (!is_usable(d, valid, k)) continue;
    rows.H.row(m) = H_full.row(k);
    rows.nu(m) = d(k) - d_pred(k);
    rows.r(m) = variance_of(k, row_variance);
    ++m;
  }
  rows.m = m;
  EkfUpdateInfo info;
  info.used = m;
  if (m == 0) return info;
  // One V for every range and no common-mode term: V = V·I, computed as the thesis's form always was.
  rows.scalar_V = row_variance == nullptr && cfg_.pair_variance.size() == 0 && cfg_.common_mode_variance == 0.0;
  const Mat3 P_prior = P_;
  detail::joint_posterior(rows, cfg_, x_, P_, info);
  x_(2) = wrap_angle(x_(2));
  R_valid_ = R_is_heading_ = false;
  if (cfg_.beta != 0.0) P_ += 2.0 * cfg_.beta * P_prior;  // DEKF (4.30)
  symmetrize(P_);
  return info;
}

EkfUpdateInfo RelativeEkf::update_sequential(const RangeVector& d, const RangeMask& valid,
                                             const RangeVector* row_variance) {
  const int nr = layout_.num_ranges();
  RangeVector d_pred;
  RangeJacobian H;
  ranges_and_jacobian(x_.head<2>(), rotation_of_state(), layout_, d_pred, H);  // (4.28) at x̂_{k+1/k}
  cfg_.bias.apply(d_pred, H);
  const Mat3 P_prior = P_;
  EkfUpdateInfo info;
  auto finish = [&](const auto& su) {
    info.used = su.used;
    if (su.used == 0) return;
    for (int i = 0; i < 3; ++i) {
      x_(i) += su.delta[i];
      for (int j = 0; j < 3; ++j) P_(i, j) = su.P[i][j];  // symmetric by construction
    }
    x_(2) = wrap_angle(x_(2));
    if (R_valid_) R_ = rotated_by(R_, su.delta[2]);  // R(ψ̂ + δψ) for the next update or exact prediction
    R_is_heading_ = false;
    if (cfg_.beta != 0.0) P_ += 2.0 * cfg_.beta * P_prior;  // DEKF (4.30)
    info.nis = su.nis;
    info.log_det_S = su.log_det;
  };
  // The usable rows, then the updates two at a time (and a last single one).
  int idx[kMaxRanges];
  int m = 0;
  for (int k = 0; k < nr; ++k)
    if (is_usable(d, valid, k)) idx[m++] = k;
  auto run = [&](auto& su, auto row) {
    int i = 0;
    for (; i + 1 < m; i += 2) {
      const int a = idx[i], b = idx[i + 1];
      su.add_pair(row(a), row(b), d(a) - d_pred(a), d(b) - d_pred(b), variance_of(a, row_variance),
                  variance_of(b, row_variance));
    }
    if (i < m) su.add(row(idx[i]), d(idx[i]) - d_pred(idx[i]), variance_of(idx[i], row_variance));
    su.flush();
    finish(su);
  };
  using Row3 = std::array<double, 3>;
  using Row4 = std::array<double, 4>;
  if (cfg_.common_mode_variance == 0.0) {
    SequentialUpdate<3> su;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) su.P[i][j] = P_(i, j);
    run(su, [&](int k) { return Row3{H(k, 0), H(k, 1), H(k, 2)}; });
  } else {
    SequentialUpdate<4> su;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) su.P[i][j] = i < 3 && j < 3 ? P_(i, j) : 0.0;
    su.P[3][3] = cfg_.common_mode_variance;
    run(su, [&](int k) { return Row4{H(k, 0), H(k, 1), H(k, 2), 1.0}; });
  }
  return info;
}

int RelativeEkf::gate(const RangeVector& d, RangeMask& valid, double gate_sigma,
                      const RangeVector& row_variance) const {
  if (row_variance.size() != 0 && row_variance.size() != layout_.num_ranges())
    throw std::invalid_argument("RelativeEkf::gate: row_variance needs one variance per range pair (or none)");
  RangeVector d_pred;
  RangeJacobian H;
  ranges_and_jacobian(x_.head<2>(), rotation_of_state(), layout_, d_pred, H);
  cfg_.bias.apply(d_pred, H);
  const RangeVector* rv = row_variance.size() != 0 ? &row_variance : nullptr;
  int rejected = 0;
  for (Eigen::Index k = 0; k < d.size(); ++k) {
    if (!valid(k) || !std::isfinite(d(k))) continue;
    const int i = static_cast<int>(k);
    const double s_kk = H.row(k) * P_ * H.row(k).transpose() + variance_of(i, rv) + cfg_.common_mode_variance;
    const double nu = d(k) - d_pred(k);
    if (nu * nu > gate_sigma * gate_sigma * s_kk) {
      valid(k) = false;
      ++rejected;
    }
  }
  return rejected;
}

double RelativeEkf::nees(const RelState& truth) const {
  RelState e = truth - x_;
  e(2) = wrap_angle(e(2));
  return e.dot(ldlt_solve3(P_, e));
}

double RelativeEkf::position_nees(const Vec2& p_true) const {
  const Vec2 e = p_true - x_.head<2>();
  return e.dot(position_covariance().ldlt().solve(e));
}

}  // namespace relsafe
