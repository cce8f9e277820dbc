#pragma once
/// @file safety_filter.hpp
/// One robot's decentralized CBF safety filter: the family's half-plane at the robot's own estimate,
/// then the exact QP over the admissible box U_ad, active only below a range threshold.
///
/// Contract: when the result is `feasible`, the returned v lies in U_ad and satisfies the family's
/// half-plane (`constraint_value` = aᵀv − b ≤ 0 up to rounding). When it is not, v is the admissible
/// input that violates the constraint least (safety_qp.hpp), `feasible` is false and the caller
/// counts it; the output is never a NaN and never a silent clip.
#include <Eigen/Core>
#include <array>
#include <span>

#include "relsafe/core/conditions.hpp"
#include "relsafe/core/safety_qp.hpp"

namespace relsafe {

/// Axis-aligned box of admissible body-frame linear velocities U_ad.
struct VelocityBox {
  Vec2 lo = Vec2(-0.5, -0.5);
  Vec2 hi = Vec2(0.5, 0.5);
  Vec2 clip(const Vec2& v) const { return v.cwiseMax(lo).cwiseMin(hi); }
  bool contains(const Vec2& v) const { return (v.array() >= lo.array()).all() && (v.array() <= hi.array()).all(); }
};

/// The support function of the box U_ad: σ(q) = max_{v ∈ U_ad} qᵀv = Σᵢ max(qᵢ loᵢ, qᵢ hiᵢ) (any scalar:
/// in intervals it encloses σ over q's box).
template <class T>
T box_support(const Vec2T<T>& q, const VelocityBox& box) {
  return scalar_max(T(q(0) * T(box.lo(0))), T(q(0) * T(box.hi(0)))) +
         scalar_max(T(q(1) * T(box.lo(1))), T(q(1) * T(box.hi(1))));
}

/// The feasibility margin of the QP min ‖v − v_ref‖² s.t. aᵀv ≤ b, v ∈ U_ad: φ = b − min_{v ∈ U_ad} aᵀv =
/// b + σ(−a). The QP is feasible exactly when φ ≥ 0: solve_box_halfplane_qp's test a·v_min − b > 0 is −φ in
/// the same floating-point operations (tests/core/safety_qp_test.cpp checks that they agree bit for bit), and
/// certify's `qp.feasible.<family>` claims prove φ ≥ 0 over the domain with this function in intervals.
template <class T>
T halfplane_feasibility_margin(const HalfPlane<T>& h, const VelocityBox& box) {
  return h.b + box_support(Vec2T<T>(T(-h.a(0)), T(-h.a(1))), box);
}

/// E‖e‖ and E‖e‖² of the position error from the estimator's covariance of the position block,
/// as fed to Theorem 6: E‖e‖² ≈ tr P_pp (exact if the estimate is unbiased with that covariance) and
/// E‖e‖ ≤ √(E‖e‖²) = √tr P_pp (Jensen), so the bound used is conservative for a consistent filter.
struct ErrorMoments {
  double m1 = 0.0;
  double m2 = 0.0;
};
inline ErrorMoments moments_from_covariance(const Mat2& P_pp) {
  const double tr = std::max(P_pp.trace(), 0.0);
  return {std::sqrt(tr), tr};
}

struct FilterConfig {
  Family family = Family::cor1;
  ConditionParams<double> params{};  ///< this robot's constants (its own w and γ)
  VelocityBox box{};
  double activation_range = 2.0;       ///< the QP runs when the smallest measured range is below this (§4.4)
  bool moments_from_estimator = true;  ///< Thm 6: take E‖e‖, E‖e‖² from the covariance, not from params
  /// Thm 6: the covariance is inflated by this factor κ ≥ 1 before the moments are taken,
  /// E‖e‖² ≈ κ tr P_pp, E‖e‖ ≤ √(κ tr P_pp) — chosen by a calibration campaign (docs/trust.md).
  double moment_inflation = 1.0;
};

struct FilterOutput {
  Vec2 v = Vec2::Zero();
  HalfPlane<double> constraint{Vec2::Zero(), 0.0};
  double constraint_value = 0.0;  ///< aᵀv − b at the output (≤ 0: satisfied)
  bool active = false;
  bool feasible = true;
};

/// The family's half-plane for one estimate p̂ of another robot's position (the one rule every filter
/// below uses): family_halfplane at p̂ with this robot's share w (`share`, w_ij + w_ji = 1) and, for
/// Thm 6 with `moments_from_estimator`, the moments of the inflated covariance κ P_pp.
inline HalfPlane<double> estimate_halfplane(const FilterConfig& cfg, const Vec2& p_hat, const Mat2& P_pp,
                                            double share) {
  ConditionParams<double> c = cfg.params;
  c.w = share;
  if (cfg.family == Family::thm6 && cfg.moments_from_estimator) {
    const ErrorMoments mom = moments_from_covariance(cfg.moment_inflation * P_pp);
    c.m1 = mom.m1;
    c.m2 = mom.m2;
  }
  return family_halfplane<double>(cfg.family, p_hat, c);
}

/// The activation rule (§4.4): a decentralized family enforces an estimate's half-plane when the
/// smallest range measured to that robot is below the activation range (strictly).
inline bool filter_enforces(const FilterConfig& cfg, double min_measured_range) {
  return cfg.family != Family::none && cfg.family != Family::centralized && min_measured_range < cfg.activation_range;
}

/// Filters `v_ref` (already inside U_ad or not; the output always is) with the family's constraint
/// at the estimate `p_hat` (this robot's share cfg.params.w) — the thesis's two-robot filter, one
/// neighbour. `P_pp` is the estimator's position covariance (used by Thm 6).
FilterOutput filter_velocity(const FilterConfig& cfg, const Vec2& v_ref, const Vec2& p_hat, double min_measured_range,
                             const Mat2& P_pp);

/// One neighbour j as robot i's filter sees it.
struct NeighbourEstimate {
  Vec2 p_hat = Vec2::Zero();  ///< p̂_ij: j's estimated position in i's body frame
  Mat2 P_pp = Mat2::Zero();   ///< its covariance (Thm 6 moments)
  double share = 0.5;         ///< w_ij, i's share of the pair's barrier; w_ij + w_ji = 1
  double min_range = 0.0;     ///< smallest range i measured to j this step (activation)
};

struct NeighbourFilterOutput {
  Vec2 v = Vec2::Zero();
  double constraint_value = 0.0;  ///< max over the enforced half-planes of aᵀv − b at the output (0: none)
  double least_violation = 0.0;   ///< MultiQpResult::least_violation of the QP (0 unless infeasible)
  int enforced = 0;               ///< neighbours whose half-plane was enforced
  QpStatus status = QpStatus::optimal;
  bool active = false;   ///< enforced > 0
  bool feasible = true;  ///< status == optimal
};

/// The decentralized filter of a robot with several neighbours (or several hypotheses of one): the
/// half-plane estimate_halfplane(cfg, p̂_ij, P_pp, w_ij) of every neighbour the activation rule
/// (filter_enforces with its own min_range) selects, and ONE exact QP over U_ad with all of them
/// (solve_box_halfplanes_qp). With exactly one enforced half-plane it is filter_velocity bit for bit
/// (the one-half-plane solver); with none, v = clip(v_ref).
///
/// `halfplanes`, when not empty (size ≥ neighbours.size()), receives every neighbour's half-plane,
/// enforced or not. No allocation.
/// Contract: when `feasible`, v ∈ U_ad satisfies every enforced half-plane up to rounding; otherwise
/// v is the QP's least-violating admissible input (status infeasible), or, beyond kMaxQpHalfPlanes
/// enforced neighbours, clip(v_ref) with status over_capacity. Never a NaN.
NeighbourFilterOutput filter_velocity_neighbours(const FilterConfig& cfg, const Vec2& v_ref,
                                                 std::span<const NeighbourEstimate> neighbours,
                                                 std::span<HalfPlane<double>> halfplanes = {});

/// One hypothesis of a multi-hypothesis estimator (twin_ekf.hpp): its position estimate, position
/// covariance and weight.
struct HypothesisEstimate {
  Vec2 p_hat = Vec2::Zero();
  Mat2 P_pp = Mat2::Zero();
  double weight = 1.0;
};

/// Most hypotheses filter_velocity_hypotheses enforces.
inline constexpr int kMaxFilterHypotheses = 8;

struct HypothesesFilterOutput {
  Vec2 v = Vec2::Zero();
  std::array<HalfPlane<double>, kMaxFilterHypotheses> constraints{};  ///< one per selected hypothesis
  std::array<int, kMaxFilterHypotheses> hypothesis{};                 ///< which hypothesis each constraint is for
  int count = 0;                                                      ///< hypotheses selected (enforced when `active`)
  double constraint_value = 0.0;  ///< max over the selected constraints of aᵀv − b at the output
  bool active = false;
  bool feasible = true;
};

/// The hypotheses filter_velocity_hypotheses enforces: every one with weight ≥ `min_weight` and the
/// heaviest one always, in order, at most kMaxFilterHypotheses; their indices go to `selected`. Returns
/// how many.
int select_filter_hypotheses(std::span<const HypothesisEstimate> hypotheses, double min_weight,
                             std::array<int, kMaxFilterHypotheses>& selected);

/// The filter while the estimate of the other robot has several hypotheses: every hypothesis with
/// weight ≥ `min_weight` — the heaviest one always — is one neighbour of filter_velocity_neighbours
/// (share cfg.params.w, range `min_measured_range`): its half-planes and activation rule, one exact QP.
/// With one selected hypothesis this is filter_velocity exactly. Thm 6 takes each hypothesis's own
/// moments. At most kMaxFilterHypotheses hypotheses are selected (the first ones in order).
HypothesesFilterOutput filter_velocity_hypotheses(const FilterConfig& cfg, const Vec2& v_ref,
                                                  std::span<const HypothesisEstimate> hypotheses,
                                                  double min_measured_range, double min_weight);

}  // namespace relsafe
