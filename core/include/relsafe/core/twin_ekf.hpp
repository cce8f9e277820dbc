#pragma once
/// @file twin_ekf.hpp
/// A twin-aware relative estimator: a bank of two EKFs (4.26)–(4.29), one in the basin of the pose and
/// one in the basin of its mirror twin (mirror_twin.hpp), weighted by the likelihood of their innovations.
/// See docs/trust.md ("A twin-aware estimator") for the design, its cost and its limits.
///
/// Per step both EKFs predict with the same measured velocities and update with the same ranges. Each
/// update's innovation ν_i ~ N(0, S_i) gives the log-likelihood ℓ_i = −½(ν_iᵀS_i⁻¹ν_i + log det S_i + m log 2π),
/// and the weights follow Bayes, w_i ∝ w_i e^{ℓ_i}, then are floored at `weight_floor` (so the accumulated
/// log-likelihood ratio is capped at log(1/floor − 1): a wrong decision can always be overturned by that
/// much evidence). The ranges are identical for a pose and its twin, so only motion with known inputs
/// separates the hypotheses (docs/trust.md).
///
/// Output: when one hypothesis carries at least `resolve_weight` it is the estimate (x̂, P) — "merged";
/// otherwise the output is the moment-matched mixture x̄ = Σ wᵢxᵢ, P̄ = Σ wᵢ(Pᵢ + (xᵢ − x̄)(xᵢ − x̄)ᵀ) (heading
/// differences wrapped about the dominant hypothesis). The safety filter does not use the mixture: it
/// enforces its condition at every hypothesis with weight ≥ `constraint_weight` (filter_velocity_hypotheses).
///
/// Re-seeding: an EKF can be dragged across the mirror line, leaving both members in one basin. When the
/// bank is resolved and the minority's position is nearer the dominant's than the dominant's twin, the
/// minority is restarted at the twin of the dominant, covariance J P Jᵀ (J = J_mirror_twin_x), keeping its weight.
///
/// Without a twin (twin_structure(layout) says why) the bank holds one EKF and is the plain EKF. Every
/// EkfConfig option (prediction, process noise, range noise, bias, common-mode error, update form) is
/// the members'; the mirror of a hypothesis keeps the configuration (the twin has the same ranges).
/// Cost: two EKF steps plus O(1) bookkeeping; no heap allocation in predict() or update().
#include <algorithm>
#include <array>

#include "relsafe/core/ekf.hpp"
#include "relsafe/core/mirror_twin.hpp"

namespace relsafe {

struct TwinEkfConfig {
  double prior_twin_weight = 0.5;   ///< initial weight of the prior's twin (0.5: the prior does not pick the basin)
  double weight_floor = 1e-6;       ///< least weight of a hypothesis
  double resolve_weight = 0.99;     ///< a hypothesis this heavy is the estimate (the bank is "resolved")
  double constraint_weight = 0.01;  ///< the filter enforces its condition for every hypothesis at least this heavy
  bool reseed = true;               ///< restart a collapsed minority at the dominant's twin
  /// After every update, replace the lighter EKF by the mirror of the heavier (state x', covariance
  /// J P Jᵀ): the weights then accumulate only the evidence of the motion (docs/trust.md). false: two
  /// independent EKFs (with `reseed`).
  bool mirror_minority = true;
  /// Likelihood tempering: the log-likelihoods are divided by max(1, NIS/m averaged over about this many
  /// updates) of the heavier EKF, so an EKF whose V understates the range noise (NIS ≫ m) does not make
  /// the weights over-confident as well. 0 turns it off.
  double nis_window = 20.0;
  /// Tempering warm-up: the running mean of NIS/m is the plain mean of the updates so far until there
  /// are `nis_window` of them (a bias-corrected EWMA), instead of an EWMA started at the consistent
  /// value 1. false: the EWMA from 1, which leaves the first updates almost untempered.
  bool nis_warmup = true;
  /// Evidence gate: an update moves the weights only when the measured motion since the last one tells
  /// the twins apart by at least this Mahalanobis distance with respect to the velocity noise Q, m =
  /// δᵀ(DQDᵀ)⁺δ with δ = Dũ the part of the prediction that differs between a pose and its mirror
  /// (D = G(x') − J G(x), G = ∂f/∂u of (3.4)). Below it the step's likelihood ratio is velocity noise,
  /// not evidence (docs/trust.md). 0 counts every step.
  double motion_gate = 9.0;
  /// Release: the minority's constraint (and, with `mirror_minority`, its replacement by the mirror of
  /// the dominant) is kept until at least this many counted updates (m ≥ motion_gate) have passed since
  /// the dominant hypothesis last changed, whatever the weights say. A confident decision from a few
  /// over-confident likelihoods then cannot drop the twin's constraint; until release the two EKFs
  /// run independently, so hypothesis 0 is the plain EKF. 0: release on the weight alone (the behaviour
  /// before; docs/trust.md measures both).
  double release_updates = 30.0;
};

struct TwinUpdateInfo {
  int used = 0;                            ///< ranges used
  std::array<double, 2> log_likelihood{};  ///< ℓ_i of this update
  bool switched = false;                   ///< the dominant hypothesis changed in this update
  bool reseeded = false;                   ///< the minority was restarted at the dominant's twin
  double likelihood_scale = 1.0;           ///< the tempering divisor used (TwinEkfConfig::nis_window)
  double motion_evidence = 0.0;            ///< m of the motion since the last update (TwinEkfConfig::motion_gate)
  bool counted = false;                    ///< the weights were updated (m ≥ motion_gate)
  bool released = true;                    ///< after this update, TwinEkf::released()
};

class TwinEkf {
 public:
  static constexpr int kMaxHypotheses = 2;

  /// Hypothesis 0 starts at (x0, P0), hypothesis 1 (when the layout has a twin) at (x0', J P0 Jᵀ).
  TwinEkf(const TagLayout& layout, const EkfConfig& ekf, const TwinEkfConfig& cfg, const RelState& x0, const Mat3& P0);

  void predict(const Twist2& u_self_meas, const Twist2& u_other_meas, double Ts);
  /// The same with the twists' step_twist computed by the caller (RelativeEkf::predict's overload).
  void predict(const StepTwist& self_meas, const StepTwist& other_meas, double Ts);
  TwinUpdateInfo update(const RangeVector& d, const RangeMask& valid = RangeMask());

  /// The output estimate and covariance (file comment).
  const RelState& state() const { return x_out_; }
  const Mat3& covariance() const { return P_out_; }
  Mat2 position_covariance() const { return P_out_.topLeftCorner<2, 2>(); }
  /// NEES eᵀP⁻¹e of the output, e = truth − x̂ (heading wrapped).
  double nees(const RelState& truth) const;

  int hypothesis_count() const { return count_; }
  const RelativeEkf& hypothesis(int i) const { return h_[static_cast<std::size_t>(i)]; }
  double weight(int i) const { return w_[static_cast<std::size_t>(i)]; }
  int dominant() const { return w_[1] > w_[0] && count_ > 1 ? 1 : 0; }
  bool resolved() const { return w_[static_cast<std::size_t>(dominant())] >= cfg_.resolve_weight; }
  /// Hypotheses with weight ≥ constraint_weight (the dominant one always counts).
  int hypotheses_above(double weight) const;
  int switches() const { return switches_; }
  /// Enough counted updates since the last change of the dominant (TwinEkfConfig::release_updates).
  bool released() const { return count_ < 2 || counted_since_switch_ >= cfg_.release_updates; }
  /// The weight the safety filter compares with constraint_weight: w_i, raised to constraint_weight
  /// while the bank is not released (so that every hypothesis stays constrained).
  double constraint_weight(int i) const {
    const double w = w_[static_cast<std::size_t>(i)];
    return released() ? w : std::max(w, cfg_.constraint_weight);
  }
  int counted_since_switch() const { return counted_since_switch_; }
  /// m = δᵀ(DQDᵀ)⁺δ of the measured inputs at x over a step of Ts (TwinEkfConfig::motion_gate), Q the
  /// velocity noise of one step (EkfConfig::step_velocity_noise); 0 without a twin.
  double motion_evidence(const RelState& x, const Twist2& u_self_meas, const Twist2& u_other_meas, double Ts) const;
  int reseeds() const { return reseeds_; }
  const TwinStructure& twin() const { return ts_; }
  const TwinEkfConfig& config() const { return cfg_; }

 private:
  void refresh_output();
  bool maybe_reseed();
  bool mirror_minority();

  TwinStructure ts_;
  TwinEkfConfig cfg_;
  EkfConfig ekf_;
  std::array<RelativeEkf, kMaxHypotheses> h_;
  std::array<double, kMaxHypotheses> w_{1.0, 0.0};
  int count_ = 1;
  int switches_ = 0;
  int reseeds_ = 0;
  double nis_ratio_ = 1.0;        ///< running mean of NIS/m (starts at the consistent value 1)
  int nis_updates_ = 0;           ///< updates in the running mean (for the warm-up)
  int counted_since_switch_ = 0;  ///< counted updates since the dominant last changed (release)
  double motion_evidence_ = 0.0;  ///< m of the last prediction (0 before the first)
  RelState x_out_ = RelState::Zero();
  Mat3 P_out_ = Mat3::Identity();
};

}  // namespace relsafe
