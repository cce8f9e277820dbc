#pragma once
/// @file ekf_joint.hpp
/// The joint measurement update of RelativeEkf (EkfUpdate::joint), in its own translation unit
/// (ekf_joint.cpp).
#include "relsafe/core/ekf.hpp"

namespace relsafe::detail {

/// Range counts with their own instantiation of the joint update (loops of compile-time length);
/// larger counts run the same code with a run-time count.
inline constexpr int kMaxFixedJointRanges = 8;

/// The usable ranges of one update, compacted: rows 0..m−1 of H (4.28), innovations ν = d̃ − d̂ and
/// variances σ_k².
struct JointRows {
  RangeJacobian H;
  RangeVector nu, r;
  int m = 0;
  bool scalar_V = false;  ///< V = range_variance·I (one V, no common-mode term): the thesis's form
};

/// x ← x + Kν, P ← (I − KH)P(I − KH)ᵀ + KVKᵀ (Joseph form of (4.29)), K = PHᵀS⁻¹, S = HPHᵀ + V with
/// V = range_variance·I (scalar_V) or diag(r) + σ_c²11ᵀ; info.nis = νᵀS⁻¹ν, info.log_det_S = log det S.
/// rows.m ≥ 1. The heading is left unwrapped. No heap allocation.
void joint_posterior(const JointRows& rows, const EkfConfig& cfg, RelState& x, Mat3& P, EkfUpdateInfo& info);

}  // namespace relsafe::detail
