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
  double activation_range = 2.0;     ///< the QP runs when the smallest measured range is below this (§4.4)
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

/// Filters `v_ref` (already inside U_ad or not; the output always is) with the family's constraint
/// at the estimate `p_hat`. `P_pp` is the estimator's position covariance (used by Thm 6).
FilterOutput filter_velocity(const FilterConfig& cfg, const Vec2& v_ref, const Vec2& p_hat, double min_measured_range,
                             const Mat2& P_pp);

/// One hypothesis of a multi-hypothesis estimator (twin_ekf.hpp): its position estimate, position
/// covariance and weight.
struct HypothesisEstimate {
  Vec2 p_hat = Vec2::Zero();
  Mat2 P_pp = Mat2::Zero();
  double weight = 1.0;
};

struct HypothesesFilterOutput {
  Vec2 v = Vec2::Zero();
  std::array<HalfPlane<double>, kMaxQpHalfPlanes> constraints{};  ///< one per enforced hypothesis
  std::array<int, kMaxQpHalfPlanes> hypothesis{};                  ///< which hypothesis each constraint is for
  int count = 0;                  ///< constraints enforced
  double constraint_value = 0.0;  ///< max over the enforced constraints of aᵀv − b at the output
  bool active = false;
  bool feasible = true;
};

/// The filter while the estimate has several hypotheses: the family's half-plane (the same
/// family_halfplane as filter_velocity) at every hypothesis with weight ≥ `min_weight` — the heaviest
/// one always — and one exact QP over U_ad with all of them (solve_box_halfplanes_qp). With one
/// constraint this is filter_velocity exactly. Thm 6 takes each hypothesis's own moments.
/// Contract: as filter_velocity, for every enforced half-plane. At most kMaxQpHalfPlanes hypotheses.
HypothesesFilterOutput filter_velocity_hypotheses(const FilterConfig& cfg, const Vec2& v_ref,
                                                  std::span<const HypothesisEstimate> hypotheses,
                                                  double min_measured_range, double min_weight);

}  // namespace relsafe
