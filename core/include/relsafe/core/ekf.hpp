#pragma once
/// @file ekf.hpp
/// Relative-state EKF (4.26)–(4.29) and its DEKF variant with the convergence-rate parameter β (4.30),
/// for any tag layout (up to kMaxTags per robot), with the options a real recording needs
/// (docs/theory.md, "Estimator"):
///
/// - prediction: the thesis's one Euler step per call, or the exact motion under constant body twists
///   over any Δt (propagate_relative_state);
/// - process noise: the thesis's per-step covariance Q of the velocity error, or white velocity noise
///   given as densities per second, linear and angular apart, for each robot (process_noise_covariance);
/// - range noise: one variance V, one per antenna pair, or one per pair for each update (row); a common-
///   mode error σ_c² shared by all ranges of an update (V = diag(σ_k²) + σ_c²·11ᵀ, the positive
///   correlation across antenna pairs); a bias per pair, constant or affine in distance (RangeBias);
/// - update: all ranges in one joint update (the form written in (4.29); LDLT of the m×m innovation
///   covariance), or sequential updates of one or two ranges each (O(m), the same posterior in exact
///   arithmetic).
///
/// The defaults are the thesis's (euler_thesis, per_step, one V, joint): the bundled thesis scenarios
/// give the numbers they always gave.
///
/// Invariant: the covariance stays symmetric positive definite — every posterior is computed in
/// Joseph form (I − KH)P̌(I − KH)ᵀ + KVKᵀ (for the sequential update, per step of one or two ranges),
/// which equals the thesis's (I − KH)P̌ for the optimal gain but keeps P symmetric PSD under rounding;
/// with β > 0 the DEKF term 2βP̌ is added (4.30). No heap allocation in predict(), update() or gate().
#include <Eigen/Core>
#include <array>

#include "relsafe/core/range_model.hpp"
#include "relsafe/core/relative_dynamics.hpp"

namespace relsafe {

/// How predict() moves the state over Ts.
enum class EkfPrediction {
  euler_thesis,  ///< x̂ + T_s f(x̂, ũ), A = I + T_s ∂f/∂x (4.26), (4.29): one Euler step per call (the thesis)
  exact_se2,     ///< the SE(2) exponentials of both held twists (propagate_relative_state), A = ∂x⁺/∂x
};

/// How the velocity noise enters predict().
enum class ProcessNoise {
  per_step,    ///< EkfConfig::Q is the covariance of the velocity error of one step: B Q Bᵀ, B of (4.27) (the thesis)
  continuous,  ///< EkfConfig::noise_density per second: Q_d = ∫ Φ G Q_c Gᵀ Φᵀ dt (process_noise_covariance)
};

/// How update() combines the ranges of one call.
enum class EkfUpdate {
  joint,       ///< one update with all m ranges: S = HPHᵀ + V (m×m), LDLT, K = PHᵀS⁻¹ — (4.29) as written
  sequential,  ///< updates of one or two ranges each, the common-mode error as a marginalized nuisance state: O(m)
};

struct EkfConfig {
  EkfPrediction prediction = EkfPrediction::euler_thesis;
  ProcessNoise process_noise = ProcessNoise::per_step;
  Mat6 Q = 0.0025 * Mat6::Identity();  ///< per_step: velocity-noise covariance Q_k (§4.4: 0.0025·I_6)
  /// continuous: densities of [self, other] (VelocityNoiseDensity). The default is the thesis's Q at its
  /// T_s = 0.25 s (Q·T_s = 6.25e-4), for both robots, linear and angular.
  std::array<VelocityNoiseDensity, 2> noise_density{{{6.25e-4, 6.25e-4}, {6.25e-4, 6.25e-4}}};
  double range_variance = 0.01;       ///< V_k = range_variance · I (§4.4: 0.01·I_4), unless pair_variance is set
  RangeVector pair_variance;          ///< empty, or σ_k² for every antenna pair (layout order)
  double common_mode_variance = 0.0;  ///< σ_c² of an error shared by all ranges of an update (0: none)
  RangeBias bias;                     ///< systematic range error per pair (none by default)
  EkfUpdate update = EkfUpdate::joint;
  double beta = 0.0;  ///< DEKF β (4.30); 0 gives the plain EKF

  /// The thesis's estimator (the defaults, spelled out).
  static EkfConfig thesis() { return EkfConfig{}; }
  /// The estimator for logs at any rate: exact prediction, white velocity noise of the given densities
  /// ([self, other]), sequential update; range noise, bias and common-mode error as set afterwards.
  static EkfConfig continuous_time(const std::array<VelocityNoiseDensity, 2>& densities) {
    EkfConfig c;
    c.prediction = EkfPrediction::exact_se2;
    c.process_noise = ProcessNoise::continuous;
    c.noise_density = densities;
    c.update = EkfUpdate::sequential;
    return c;
  }

  /// Covariance of the velocity error of one step of length Ts as the per-step model sees it: Q for
  /// per_step; for continuous, white noise averaged over the step, diag(q)/Ts (same Ts-invariance as Q).
  Mat6 step_velocity_noise(double Ts) const;
  /// The configuration for the other robot's EKF of the same layout (`layout` is this EKF's): the
  /// densities swapped, every per-pair vector in the order of layout.swapped().
  EkfConfig swapped(const TagLayout& layout) const;
};

struct EkfUpdateInfo {
  int used = 0;            ///< ranges used in this update
  double nis = 0.0;        ///< normalized innovation squared νᵀS⁻¹ν
  double log_det_S = 0.0;  ///< log det S of the innovation covariance (for likelihoods, twin_ekf.hpp)
};

class RelativeEkf {
 public:
  /// @throws std::invalid_argument when a per-pair vector of `cfg` does not have layout.num_ranges()
  /// entries, a variance is not positive, or a bias slope is ≤ −1.
  RelativeEkf(const TagLayout& layout, const EkfConfig& cfg, const RelState& x0, const Mat3& P0);

  /// Prediction over Ts with the measured twists held constant (EkfConfig::prediction, ::process_noise).
  /// euler_thesis + per_step is (4.29) with the Euler step x̂ + T_s f(x̂, ũ_self, ũ_other) and A_k, B_k
  /// of (4.26)–(4.27).
  void predict(const Twist2& u_self_meas, const Twist2& u_other_meas, double Ts);
  /// The same with the twists' step_twist(ũ, Ts) computed by the caller (a robot's, once per step for all
  /// its pairs); bit for bit the prediction above.
  void predict(const StepTwist& self_meas, const StepTwist& other_meas, double Ts);

  /// Measurement update of (4.29)/(4.30) with the ranges `d` (layout order). Entries whose `valid`
  /// flag is false (or all entries when `valid` is empty) are skipped when missing (non-finite).
  EkfUpdateInfo update(const RangeVector& d, const RangeMask& valid = RangeMask());
  /// The same with this update's own variances σ_k² (one per pair, > 0) in place of the configured ones;
  /// the common-mode variance is added as configured.
  EkfUpdateInfo update(const RangeVector& d, const RangeMask& valid, const RangeVector& row_variance);

  /// Innovation gating: clears `valid(k)` for every range whose innovation exceeds `gate_sigma`
  /// standard deviations of its predicted innovation, |d_k − d̂_k| > gate_sigma·√S_kk with d̂_k the
  /// predicted (biased) range and S_kk = H_k P H_kᵀ + σ_k² + σ_c² (S of (4.29)). `valid` must have
  /// num_ranges entries; `row_variance` as in update() (empty: the configured variances).
  /// Returns the number of ranges rejected.
  int gate(const RangeVector& d, RangeMask& valid, double gate_sigma,
           const RangeVector& row_variance = RangeVector()) const;

  const RelState& state() const { return x_; }
  /// rotation(ψ̂) of the current estimate, bit for bit (kept from an Euler prediction, else computed).
  Mat2 heading_rotation() const { return R_is_heading_ ? R_ : rotation(x_(2)); }
  const Mat3& covariance() const { return P_; }
  Mat2 position_covariance() const { return P_.topLeftCorner<2, 2>(); }
  const TagLayout& layout() const { return layout_; }
  const EkfConfig& config() const { return cfg_; }

  /// NEES of the full state, eᵀP⁻¹e with e = truth − x̂ (heading error wrapped).
  double nees(const RelState& truth) const;
  /// NEES of the position block alone.
  double position_nees(const Vec2& p_true) const;

 private:
  EkfUpdateInfo update_joint(const RangeVector& d, const RangeMask& valid, const RangeVector* row_variance);
  EkfUpdateInfo update_sequential(const RangeVector& d, const RangeMask& valid, const RangeVector* row_variance);
  double variance_of(int k, const RangeVector* row_variance) const {
    return row_variance ? (*row_variance)(k)
                        : (cfg_.pair_variance.size() > 0 ? cfg_.pair_variance(k) : cfg_.range_variance);
  }

  /// R(ψ̂) for ranges_and_jacobian and the exact prediction: the one the exact prediction composed, carried
  /// through sequential updates by angle addition, else computed.
  Mat2 rotation_of_state() const { return R_valid_ ? R_ : rotation(x_(2)); }

  TagLayout layout_;
  EkfConfig cfg_;
  RelState x_;
  Mat3 P_;
  Mat2 R_ = Mat2::Identity();  ///< R(ψ̂) after a prediction and a sequential update (valid while R_valid_)
  bool R_valid_ = false;
  bool R_is_heading_ = false;  ///< R_ = rotation(ψ̂) exactly (an Euler prediction; the exact one composes R(ψ⁺))
};

}  // namespace relsafe
