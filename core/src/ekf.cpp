#include "relsafe/core/ekf.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

namespace relsafe {
namespace {
using InnovCov = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRanges, kMaxRanges>;
using GainT = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxRanges, 3>;  // Kᵀ

void symmetrize(Mat3& P) { P = 0.5 * (P + P.transpose()).eval(); }

bool is_usable(const RangeVector& d, const RangeMask& valid, int k) {
  return (valid.size() == 0 || valid(k)) && std::isfinite(d(k));
}

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

/// Scalar updates, one range at a time, of the deviation δ from the linearization point x̌ (all rows and
/// innovations are evaluated at x̌, so the result is the joint update's): for a row h, innovation ν and
/// variance r, with g = Ph and s = hᵀg + r, the gain is k = g/s, δ += k(ν − hᵀδ) and, in Joseph form,
/// P ← (I − khᵀ) P (I − khᵀ)ᵀ + r kkᵀ. N = 4 carries the common-mode error c ~ N(0, σ_c²) as a fourth
/// state whose row entry is 1 (d_k = h_k(x) + c + ε_k): the x-block of the result is the joint update
/// with V = diag(r) + σ_c² 11ᵀ, and c is then marginalized (dropped). The chain rule of the Gaussian
/// innovation density gives νᵀS⁻¹ν = Σ e²/s and log det S = Σ log s.
template <int N>
struct SequentialUpdate {
  using MatN = Eigen::Matrix<double, N, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  MatN P;
  VecN delta = VecN::Zero();
  double nis = 0.0;
  double log_det = 0.0;
  double det_block = 1.0;  // product of the last few s (one log per 8 ranges)
  int in_block = 0;
  int used = 0;

  void add(const VecN& h, double nu, double r) {
    const VecN g = P * h;
    const double s = h.dot(g) + r;
    if (!(s > 0.0)) return;  // a zero row with zero variance carries nothing
    const VecN k = g / s;
    const double e = nu - h.dot(delta);
    delta += k * e;
    const MatN A = MatN::Identity() - k * h.transpose();
    P = A * P * A.transpose() + r * (k * k.transpose());
    nis += e * e / s;
    det_block *= s;
    if (++in_block == 8) flush();
    ++used;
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
  const bool euler = cfg_.prediction == EkfPrediction::euler_thesis;
  if (euler && cfg_.process_noise == ProcessNoise::per_step) {  // the thesis's (4.29), as it has always been computed
    const Mat3 A = discrete_transition_jacobian(x_, u_self_meas, u_other_meas, Ts);  // (4.26)
    const Mat36 B = discrete_noise_jacobian(x_, Ts);                                  // (4.27)
    x_ += Ts * relative_dynamics(x_, u_self_meas, u_other_meas);                     // (4.29) x̂_{k+1/k}
    x_(2) = wrap_angle(x_(2));
    P_ = A * P_ * A.transpose() + B * cfg_.Q * B.transpose();  // (4.29) P̂_{k+1/k}
    symmetrize(P_);
    return;
  }
  Mat3 Phi, Qd;
  if (euler) {  // Euler step with the first-order discretization of the continuous noise
    Phi = discrete_transition_jacobian(x_, u_self_meas, u_other_meas, Ts);
    Qd = process_noise_covariance_first_order(x_, Ts, cfg_.noise_density[0], cfg_.noise_density[1]);
    x_ += Ts * relative_dynamics(x_, u_self_meas, u_other_meas);
    x_(2) = wrap_angle(x_(2));
  } else {  // exact constant-twist motion
    const detail::RelativeMotion mo = detail::relative_motion(x_, u_self_meas, u_other_meas, Ts);
    if (cfg_.process_noise == ProcessNoise::per_step) {
      Mat36 Ju;  // the velocity error of the step held over it: δx⁺ = (∂x⁺/∂u) w
      detail::relative_motion_jacobians(mo, u_self_meas, u_other_meas, Ts, &Phi, &Ju);
      Qd = Ju * cfg_.Q * Ju.transpose();
    } else {
      detail::relative_motion_jacobians(mo, u_self_meas, u_other_meas, Ts, &Phi, nullptr);
      Qd = detail::process_noise_covariance(mo, u_self_meas, u_other_meas, Ts, cfg_.noise_density[0],
                                            cfg_.noise_density[1]);
    }
    x_ = mo.x_end;
  }
  P_ = Phi * P_ * Phi.transpose() + Qd;
  symmetrize(P_);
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
  ranges_and_jacobian(x_, layout_, d_pred, H_full);  // (4.28) at x̂_{k+1/k}
  cfg_.bias.apply(d_pred, H_full);
  RangeJacobian H(nr, 3);
  RangeVector nu(nr), r(nr);
  int m = 0;
  for (int k = 0; k < nr; ++k) {
    if (!is_usable(d, valid, k)) continue;
    H.row(m) = H_full.row(k);
    nu(m) = d(k) - d_pred(k);
    r(m) = variance_of(k, row_variance);
    ++m;
  }
  EkfUpdateInfo info;
  info.used = m;
  if (m == 0) return info;
  H.conservativeResize(m, 3);
  nu.conservativeResize(m);
  r.conservativeResize(m);
  // One V for every range and no common-mode term: V = V·I, computed as the thesis's form always was.
  const bool scalar_V = row_variance == nullptr && cfg_.pair_variance.size() == 0 && cfg_.common_mode_variance == 0.0;

  InnovCov S = H * P_ * H.transpose();
  InnovCov V;
  if (scalar_V) {
    S.diagonal().array() += cfg_.range_variance;  // S_{k+1} = HPHᵀ + V
  } else {
    V = InnovCov::Constant(m, m, cfg_.common_mode_variance);  // σ_c² 11ᵀ + diag(σ_k²)
    V.diagonal() += r;
    S += V;
  }
  const Eigen::LDLT<InnovCov> ldlt(S);
  const GainT KT = ldlt.solve(H * P_);  // Kᵀ = S⁻¹ H P (P symmetric)
  const Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxRanges> K = KT.transpose();
  info.nis = nu.dot(ldlt.solve(nu));
  info.log_det_S = ldlt.vectorD().array().log().sum();

  const Mat3 P_prior = P_;
  x_ += K * nu;
  x_(2) = wrap_angle(x_(2));
  const Mat3 IKH = Mat3::Identity() - K * H;
  if (scalar_V)
    P_ = IKH * P_prior * IKH.transpose() + cfg_.range_variance * (K * K.transpose());  // Joseph form of (4.29)
  else
    P_ = IKH * P_prior * IKH.transpose() + K * V * K.transpose();
  if (cfg_.beta != 0.0) P_ += 2.0 * cfg_.beta * P_prior;  // DEKF (4.30)
  symmetrize(P_);
  return info;
}

EkfUpdateInfo RelativeEkf::update_sequential(const RangeVector& d, const RangeMask& valid,
                                             const RangeVector* row_variance) {
  const int nr = layout_.num_ranges();
  RangeVector d_pred;
  RangeJacobian H;
  ranges_and_jacobian(x_, layout_, d_pred, H);  // (4.28) at x̂_{k+1/k}
  cfg_.bias.apply(d_pred, H);
  const Mat3 P_prior = P_;
  EkfUpdateInfo info;
  auto finish = [&](const auto& su) {
    info.used = su.used;
    if (su.used == 0) return;
    x_ += su.delta.template head<3>();
    x_(2) = wrap_angle(x_(2));
    P_ = su.P.template topLeftCorner<3, 3>();
    if (cfg_.beta != 0.0) P_ += 2.0 * cfg_.beta * P_prior;  // DEKF (4.30)
    symmetrize(P_);
    info.nis = su.nis;
    info.log_det_S = su.log_det;
  };
  if (cfg_.common_mode_variance == 0.0) {
    SequentialUpdate<3> su{P_};
    for (int k = 0; k < nr; ++k)
      if (is_usable(d, valid, k)) su.add(H.row(k).transpose(), d(k) - d_pred(k), variance_of(k, row_variance));
    su.flush();
    finish(su);
  } else {
    SequentialUpdate<4> su{Eigen::Matrix4d::Zero()};
    su.P.topLeftCorner<3, 3>() = P_;
    su.P(3, 3) = cfg_.common_mode_variance;
    for (int k = 0; k < nr; ++k)
      if (is_usable(d, valid, k)) {
        const Eigen::Vector4d h(H(k, 0), H(k, 1), H(k, 2), 1.0);
        su.add(h, d(k) - d_pred(k), variance_of(k, row_variance));
      }
    su.flush();
    finish(su);
  }
  return info;
}

int RelativeEkf::gate(const RangeVector& d, RangeMask& valid, double gate_sigma, const RangeVector& row_variance) const {
  if (row_variance.size() != 0 && row_variance.size() != layout_.num_ranges())
    throw std::invalid_argument("RelativeEkf::gate: row_variance needs one variance per range pair (or none)");
  RangeVector d_pred;
  RangeJacobian H;
  ranges_and_jacobian(x_, layout_, d_pred, H);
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
  return e.dot(P_.ldlt().solve(e));
}

double RelativeEkf::position_nees(const Vec2& p_true) const {
  const Vec2 e = p_true - x_.head<2>();
  return e.dot(position_covariance().ldlt().solve(e));
}

}  // namespace relsafe
