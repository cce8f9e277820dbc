#include "ekf_joint.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace relsafe::detail {
namespace {

/// S = LDLᵀ of the m×m innovation covariance in an array of capacity Cap ≥ m (row-major, stride m, lower
/// triangle), without pivoting: S = HPHᵀ + V is symmetric positive semidefinite, and a pivot that is
/// not above the smallest normal double is a direction S does not see — its column of L is zero and
/// solve() leaves that component at 0 (as Eigen's LDLT does with a zero pivot).
template <int Cap>
class SmallLdlt {
 public:
  /// Factors the lower triangle of `S` (row-major, stride m) in place.
  SmallLdlt(std::array<double, Cap * Cap>& S, int m) : L_(S), m_(m) {
    for (int j = 0; j < m; ++j) {
      double* Lj = &L_[static_cast<std::size_t>(j * m)];
      double dj = Lj[j];
      for (int k = 0; k < j; ++k) {
        w_[static_cast<std::size_t>(k)] = Lj[k] * d_[static_cast<std::size_t>(k)];  // L_jk d_k
        dj -= Lj[k] * w_[static_cast<std::size_t>(k)];
      }
      d_[static_cast<std::size_t>(j)] = dj;
      const bool pivot = dj > std::numeric_limits<double>::min();
      inv_d_[static_cast<std::size_t>(j)] = pivot ? 1.0 / dj : 0.0;
      for (int i = j + 1; i < m; ++i) {
        double* Li = &L_[static_cast<std::size_t>(i * m)];
        double s = Li[j];
        for (int k = 0; k < j; ++k) s -= Li[k] * w_[static_cast<std::size_t>(k)];
        Li[j] = s * inv_d_[static_cast<std::size_t>(j)];
      }
    }
  }
  /// b ← S⁻¹b (L y = b, z = D⁻¹y, Lᵀ x = z) for `cols` right-hand sides stored as b[k·cols + c].
  template <int cols>
  void solve(double* b) const {
    for (int i = 0; i < m_; ++i) {
      const double* Li = &L_[static_cast<std::size_t>(i * m_)];
      for (int k = 0; k < i; ++k)
        for (int c = 0; c < cols; ++c) b[i * cols + c] -= Li[k] * b[k * cols + c];
    }
    for (int i = 0; i < m_; ++i)
      for (int c = 0; c < cols; ++c) b[i * cols + c] *= inv_d_[static_cast<std::size_t>(i)];
    for (int i = m_ - 1; i >= 0; --i) {
      const double* Li = &L_[static_cast<std::size_t>(i * m_)];
      for (int k = 0; k < i; ++k)
        for (int c = 0; c < cols; ++c) b[k * cols + c] -= Li[k] * b[i * cols + c];
    }
  }
  double log_det() const {
    double s = 0.0;
    for (int j = 0; j < m_; ++j) s += std::log(d_[static_cast<std::size_t>(j)]);
    return s;
  }

 private:
  std::array<double, Cap * Cap>& L_;
  int m_;
  std::array<double, Cap> d_, inv_d_, w_;
};

/// M > 0: exactly M ranges (the loops of compile-time length, unrolled); M = 0: any m ≤ kMaxRanges. The
/// same operations in the same order either way, so every M gives the same bits.
template <int M>
void joint_posterior_of(const JointRows& rows, const EkfConfig& cfg, RelState& x, Mat3& P, EkfUpdateInfo& info) {
  constexpr int Cap = M > 0 ? M : kMaxRanges;
  const int m = M > 0 ? M : rows.m;
  // G = H P (m×3, row k = (P h_k)ᵀ, P symmetric), S = HPHᵀ + V (lower triangle).
  std::array<Vec3, Cap> G;
  std::array<double, Cap * Cap> S;
  for (int k = 0; k < m; ++k) G[static_cast<std::size_t>(k)] = P * rows.H.row(k).transpose();
  const double cm = rows.scalar_V ? 0.0 : cfg.common_mode_variance;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j <= i; ++j)
      S[static_cast<std::size_t>(i * m + j)] = rows.H.row(i).dot(G[static_cast<std::size_t>(j)]) + cm;
    S[static_cast<std::size_t>(i * m + i)] += rows.scalar_V ? cfg.range_variance : rows.r(i);  // S_{k+1} = HPHᵀ + V
  }
  const SmallLdlt<Cap> ldlt(S, m);
  // Kᵀ = S⁻¹ H P, with S⁻¹ν as a fourth column.
  std::array<double, 4 * Cap> KT;
  for (int k = 0; k < m; ++k) {
    const Vec3& g = G[static_cast<std::size_t>(k)];
    for (int c = 0; c < 3; ++c) KT[static_cast<std::size_t>(4 * k + c)] = g(c);
    KT[static_cast<std::size_t>(4 * k + 3)] = rows.nu(k);
  }
  ldlt.template solve<4>(KT.data());
  Vec3 dx = Vec3::Zero();
  Mat3 KH = Mat3::Zero();
  Mat3 KVK = Mat3::Zero();  // K diag(r) Kᵀ (or range_variance·KKᵀ)
  Vec3 K1 = Vec3::Zero();   // K·1, for the common-mode part σ_c² (K1)(K1)ᵀ
  double nis = 0.0;
  for (int k = 0; k < m; ++k) {
    const Vec3 Kk(KT[static_cast<std::size_t>(4 * k)], KT[static_cast<std::size_t>(4 * k + 1)],
                  KT[static_cast<std::size_t>(4 * k + 2)]);
    const double nu = rows.nu(k);
    dx += Kk * nu;
    nis += nu * KT[static_cast<std::size_t>(4 * k + 3)];
    KH += Kk * rows.H.row(k);
    KVK += (rows.scalar_V ? cfg.range_variance : rows.r(k)) * (Kk * Kk.transpose());
    K1 += Kk;
  }
  if (cm != 0.0) KVK += cm * (K1 * K1.transpose());
  info.nis = nis;
  info.log_det_S = ldlt.log_det();
  x += dx;
  const Mat3 IKH = Mat3::Identity() - KH;
  P = IKH * P * IKH.transpose() + KVK;  // Joseph form of (4.29)
}

template <int... Ms>
void dispatch(std::integer_sequence<int, Ms...>, const JointRows& rows, const EkfConfig& cfg, RelState& x, Mat3& P,
              EkfUpdateInfo& info) {
  const bool fixed = ((rows.m == Ms + 1 && (joint_posterior_of<Ms + 1>(rows, cfg, x, P, info), true)) || ...);
  if (!fixed) joint_posterior_of<0>(rows, cfg, x, P, info);
}

}  // namespace

void joint_posterior(const JointRows& rows, const EkfConfig& cfg, RelState& x, Mat3& P, EkfUpdateInfo& info) {
  dispatch(std::make_integer_sequence<int, kMaxFixedJointRanges>(), rows, cfg, x, P, info);
}

}  // namespace relsafe::detail
