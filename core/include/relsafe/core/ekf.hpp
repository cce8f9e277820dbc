#pragma once
/// @file ekf.hpp
/// Relative-state EKF (4.26)–(4.29) and its DEKF variant with the convergence-rate parameter β (4.30).
///
/// Each robot runs one, on its own range measurements and the (noisy) velocities of both robots.
/// Invariant: the covariance stays symmetric positive definite — the posterior is computed in
/// Joseph form (I − KH)P̌(I − KH)ᵀ + KVKᵀ, which equals the thesis's (I − KH)P̌ for the optimal
/// gain but keeps P symmetric PSD under rounding; with β > 0 the DEKF term 2βP̌ is added (4.30).
/// No heap allocation in predict() or update().
#include <Eigen/Core>

#include "relsafe/core/range_model.hpp"
#include "relsafe/core/relative_dynamics.hpp"

namespace relsafe {

struct EkfConfig {
  Mat6 Q = 0.0025 * Mat6::Identity();  ///< velocity-noise covariance Q_k (§4.4: 0.0025·I_6)
  double range_variance = 0.01;        ///< V_k = range_variance · I (§4.4: 0.01·I_4)
  double beta = 0.0;                   ///< DEKF β (4.30); 0 gives the plain EKF
};

struct EkfUpdateInfo {
  int used = 0;         ///< ranges used in this update
  double nis = 0.0;     ///< normalized innovation squared νᵀS⁻¹ν
  double log_det_S = 0.0;  ///< log det S of the innovation covariance (for likelihoods, twin_ekf.hpp)
};

class RelativeEkf {
 public:
  RelativeEkf(const TagLayout& layout, const EkfConfig& cfg, const RelState& x0, const Mat3& P0);

  /// Prediction of (4.29) with the Euler step x̂ + T_s f(x̂, ũ_self, ũ_other) and A_k, B_k of (4.26)–(4.27).
  void predict(const Twist2& u_self_meas, const Twist2& u_other_meas, double Ts);

  /// Measurement update of (4.29)/(4.30) with the ranges `d` (layout order). Entries whose `valid`
  /// flag is false (or all entries when `valid` is empty) are skipped when missing.
  EkfUpdateInfo update(const RangeVector& d, const RangeMask& valid = RangeMask());

  /// Innovation gating: clears `valid(k)` for every range whose innovation exceeds `gate_sigma`
  /// standard deviations of its predicted innovation, |d_k − d_k(x̂)| > gate_sigma·√S_kk (S of (4.29)).
  /// `valid` must have num_ranges entries. Returns the number of ranges rejected.
  int gate(const RangeVector& d, RangeMask& valid, double gate_sigma) const;

  const RelState& state() const { return x_; }
  const Mat3& covariance() const { return P_; }
  Mat2 position_covariance() const { return P_.topLeftCorner<2, 2>(); }
  const TagLayout& layout() const { return layout_; }

  /// NEES of the full state, eᵀP⁻¹e with e = truth − x̂ (heading error wrapped).
  double nees(const RelState& truth) const;
  /// NEES of the position block alone.
  double position_nees(const Vec2& p_true) const;

 private:
  TagLayout layout_;
  EkfConfig cfg_;
  RelState x_;
  Mat3 P_;
};

}  // namespace relsafe
