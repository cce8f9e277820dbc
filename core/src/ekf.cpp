#include "relsafe/core/ekf.hpp"

#include <Eigen/Cholesky>

namespace relsafe {
namespace {
using InnovCov = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRanges, kMaxRanges>;
using GainT = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxRanges, 3>;  // Kᵀ

void symmetrize(Mat3& P) { P = 0.5 * (P + P.transpose()).eval(); }
}  // namespace

RelativeEkf::RelativeEkf(const TagLayout& layout, const EkfConfig& cfg, const RelState& x0, const Mat3& P0)
    : layout_(layout), cfg_(cfg), x_(x0), P_(P0) {
  x_(2) = wrap_angle(x_(2));
  symmetrize(P_);
}

void RelativeEkf::predict(const Twist2& u_self_meas, const Twist2& u_other_meas, double Ts) {
  const Mat3 A = discrete_transition_jacobian(x_, u_self_meas, u_other_meas, Ts);  // (4.26)
  const Mat36 B = discrete_noise_jacobian(x_, Ts);                                  // (4.27)
  x_ += Ts * relative_dynamics(x_, u_self_meas, u_other_meas);                     // (4.29) x̂_{k+1/k}
  x_(2) = wrap_angle(x_(2));
  P_ = A * P_ * A.transpose() + B * cfg_.Q * B.transpose();  // (4.29) P̂_{k+1/k}
  symmetrize(P_);
}

EkfUpdateInfo RelativeEkf::update(const RangeVector& d, const RangeMask& valid) {
  const int nr = layout_.num_ranges();
  const RangeVector d_pred = ranges(x_, layout_);
  const RangeJacobian H_full = relative_range_jacobian(x_, layout_);  // (4.28) at x̂_{k+1/k}
  RangeJacobian H(nr, 3);
  RangeVector nu(nr);
  int m = 0;
  for (int k = 0; k < nr; ++k) {
    const bool ok = (valid.size() == 0 || valid(k)) && std::isfinite(d(k));
    if (!ok) continue;
    H.row(m) = H_full.row(k);
    nu(m) = d(k) - d_pred(k);
    ++m;
  }
  EkfUpdateInfo info;
  info.used = m;
  if (m == 0) return info;
  H.conservativeResize(m, 3);
  nu.conservativeResize(m);

  InnovCov S = H * P_ * H.transpose();
  S.diagonal().array() += cfg_.range_variance;                  // S_{k+1} = HPHᵀ + V
  const Eigen::LDLT<InnovCov> ldlt(S);
  const GainT KT = ldlt.solve(H * P_);                          // Kᵀ = S⁻¹ H P (P symmetric)
  const Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxRanges> K = KT.transpose();
  info.nis = nu.dot(ldlt.solve(nu));
  info.log_det_S = ldlt.vectorD().array().log().sum();

  const Mat3 P_prior = P_;
  x_ += K * nu;
  x_(2) = wrap_angle(x_(2));
  const Mat3 IKH = Mat3::Identity() - K * H;
  P_ = IKH * P_prior * IKH.transpose() + cfg_.range_variance * (K * K.transpose());  // Joseph form of (4.29)
  if (cfg_.beta != 0.0) P_ += 2.0 * cfg_.beta * P_prior;                             // DEKF (4.30)
  symmetrize(P_);
  return info;
}

int RelativeEkf::gate(const RangeVector& d, RangeMask& valid, double gate_sigma) const {
  const RangeVector d_pred = ranges(x_, layout_);
  const RangeJacobian H = relative_range_jacobian(x_, layout_);
  int rejected = 0;
  for (Eigen::Index k = 0; k < d.size(); ++k) {
    if (!valid(k) || !std::isfinite(d(k))) continue;
    const double s_kk = H.row(k) * P_ * H.row(k).transpose() + cfg_.range_variance;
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
