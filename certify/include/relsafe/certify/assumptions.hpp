#pragma once
/// @file assumptions.hpp
/// Assumption checks of a parameter set, decided exactly (GMP rationals):
///   - `assumption.kb_ball`: U_ad lies inside the k_b ball (Assumption 1) — the box is the convex hull
///     of its corners and the ball is convex, so it suffices that every corner has ‖v‖² ≤ k_b²;
///   - `assumption.weights`: w₁ + w₂ = 1, with the shares read as the exact decimals written in the
///     file (0.3 and 0.7 sum to 1; their binary doubles do not).
#include <array>
#include <string>
#include <vector>

#include "relsafe/sim/params.hpp"

namespace relsafe::certify {

struct AssumptionResult {
  bool holds = false;
  std::string statement;  ///< in words, with the thesis's reference
  std::string evidence;   ///< the exact comparison(s) that decided it
  double margin = 0.0;    ///< kb_ball: k_b² − max corner ‖v‖²; weights: −|w₁ + w₂ − 1|
  std::vector<std::pair<std::string, std::string>> witness;  ///< the failing corner / the sum, exactly
  /// The exact numbers that decided it, for the proof file (proof_export.cpp), each "n" or "n/d".
  struct Corner {
    std::string x, y, norm2;  ///< a corner of U_ad and its |v|²
  };
  std::string kb, kb2;                                ///< kb_ball
  std::array<std::array<std::string, 2>, 2> v_box{};  ///< kb_ball: [[lo_x, hi_x], [lo_y, hi_y]]
  std::vector<Corner> corners;                        ///< kb_ball: (lo|hi, lo|hi), x first
  std::string margin_exact;          ///< kb_ball: k_b² − max corner |v|²; weights: −|w1 + w2 − 1|
  std::string w1, w2, sum, read_as;  ///< weights
};

AssumptionResult check_kb_ball(const ParameterSet& ps);
AssumptionResult check_weights(const ParameterSet& ps);

/// The exact rational value "p/q" of a decimal literal such as "0.3", "-1.5e-2" or "2"; throws
/// std::invalid_argument for anything else.
std::string exact_decimal(const std::string& literal);

}  // namespace relsafe::certify
