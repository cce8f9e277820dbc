#pragma once
/// @file markov_margin.hpp
/// thm6.markov's margin, bounded rigorously. The proof of Theorem 6 gives P(Γ₁ > z*) ≤ E Γ₁ / z* = η/2 at
/// z* = (2/η) E Γ₁ (5.17) by Markov's inequality; the margin is η/2 minus the worst case of that probability over
/// the laws of ‖e‖ ≥ 0 with E‖e‖ = m1, E‖e‖² = m2 (verify/markov.hpp's worst_case_tail). The threshold r* with
/// Γ₁(r*) = z* is a root of a quadratic, irrational in general: it is bracketed by doubles r_lo ≤ r* ≤ r_hi,
/// checked in exact rationals (Γ₁(r_lo) ≤ z* ≤ Γ₁(r_hi), Γ₁ nondecreasing on r ≥ 0), and the worst-case tail —
/// nonincreasing in its threshold — is evaluated exactly at r_lo, so η/2 − tail(r_lo) is a lower bound of the
/// margin. The proof file of thm6.markov records these numbers (relsafe::proofcheck re-validates them).
#include <optional>
#include <string>

#include "relsafe/core/conditions.hpp"

namespace relsafe::certify {

struct MarkovMargin {
  std::string expected_gamma1;  ///< E Γ₁ = k_b m1 + wα(m2 + 4R m1), exact
  std::string z_star;           ///< (2/η) E Γ₁, exact
  std::string markov_bound;     ///< E Γ₁ / z* = η/2, exact
  double r_lo = 0.0, r_hi = 0.0;
  std::string regime;        ///< the worst-case tail's regime at r_lo
  std::string sup_at_r_lo;   ///< the worst-case tail at r_lo, exact
  std::string margin_exact;  ///< η/2 − sup_at_r_lo
  double margin = 0.0;       ///< margin_exact rounded down
};

/// The bound for one robot's constants; nothing when Markov's step does not apply as stated (E Γ₁ ≤ 0, η ≤ 0,
/// a negative coefficient of Γ₁, or moments no law has: m1 < 0 or m1² > m2).
std::optional<MarkovMargin> markov_margin(const ConditionParams<double>& c);

}  // namespace relsafe::certify
