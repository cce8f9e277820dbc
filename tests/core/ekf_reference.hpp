#pragma once
// The textbook EKF update, written from (4.28)–(4.29) independently of ekf.cpp: the test oracle of
// ekf_test.cpp and ekf_options_test.cpp.
#include <Eigen/Core>
#include <Eigen/LU>
#include <vector>

#include "relsafe/core/range_model.hpp"

namespace relsafe::testing {

/// x ← x + Kν, P ← (I − KH)P (the non-Joseph form) with the rows `rows` of the measurement, S = HPHᵀ + V,
/// V = diag(var[k]) + common·11ᵀ, the predicted ranges c_k + (1 + s_k) d_k(x) of `bias` and their rows
/// (1 + s_k) H_k.
inline void reference_update(RelState& x, Mat3& P, const RangeVector& d, const std::vector<int>& rows,
                             const TagLayout& layout, const std::vector<double>& var, double common = 0.0,
                             const RangeBias& bias = RangeBias::none()) {
  RangeVector d_pred = ranges(x, layout);
  RangeJacobian H_full = relative_range_jacobian(x, layout);
  for (Eigen::Index k = 0; k < d_pred.size(); ++k) {
    const double c = bias.kind == RangeBias::Kind::none ? 0.0 : bias.offset(k);
    const double s = bias.kind == RangeBias::Kind::affine ? bias.slope(k) : 0.0;
    d_pred(k) = c + (1.0 + s) * d_pred(k);
    H_full.row(k) *= 1.0 + s;
  }
  const int m = static_cast<int>(rows.size());
  Eigen::MatrixXd H(m, 3), V = Eigen::MatrixXd::Constant(m, m, common);
  Eigen::VectorXd nu(m);
  for (int i = 0; i < m; ++i) {
    const int k = rows[static_cast<std::size_t>(i)];
    H.row(i) = H_full.row(k);
    nu(i) = d(k) - d_pred(k);
    V(i, i) += var[static_cast<std::size_t>(k)];
  }
  const Eigen::MatrixXd S = H * P * H.transpose() + V;
  const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
  x += K * nu;
  x(2) = wrap_angle(x(2));
  P = ((Mat3::Identity() - K * H) * P).eval();
}

/// The same with one variance for every range.
inline void reference_update(RelState& x, Mat3& P, const RangeVector& d, const std::vector<int>& rows,
                             const TagLayout& layout, double var) {
  reference_update(x, P, d, rows, layout, std::vector<double>(static_cast<std::size_t>(d.size()), var));
}

}  // namespace relsafe::testing
