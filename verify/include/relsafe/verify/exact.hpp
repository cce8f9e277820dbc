#pragma once
/// @file exact.hpp
/// Exact re-check of a claim at a witness: the claim's templated function (claim_functions.hpp)
/// evaluated in CGAL's exact rationals (CGAL::Exact_rational, GMP's mpq) — or, for the claims
/// that take a square root (prop1's ‖p̂‖, lipschitz.linear's ‖p − q‖), in CORE::Expr, the number
/// type of CGAL::Exact_predicates_exact_constructions_kernel_with_sqrt, whose comparisons are exact.
///
/// A falsifier reports a violation only when `evaluate_exactly(...).counterexample()` holds: every
/// coordinate lies in its interval, every hypothesis holds and the conclusion fails, all decided
/// without rounding. A worst case sitting exactly on the bound (violation 0) is therefore never a
/// counterexample. No CGAL type appears in this header; the exact code lives in exact.cpp.
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "relsafe/verify/claims.hpp"

namespace relsafe::verify {

/// A witness coordinate in exact form: the rational num/den when den > 0, otherwise the exact
/// binary value of the double `approx` (every finite double is a rational number).
struct ExactNumber {
  double approx = 0.0;
  std::int64_t num = 0;
  std::int64_t den = 0;

  static ExactNumber of_double(double x) { return {x, 0, 0}; }
  /// num/den in lowest terms with den > 0 (den ≠ 0 required).
  static ExactNumber ratio(std::int64_t num, std::int64_t den);
  bool is_ratio() const { return den > 0; }
};

/// "3/4", "-2", or for a double the shortest decimal that reads back as the same double.
std::string to_string(const ExactNumber& x);
std::vector<ExactNumber> exact_numbers(std::span<const double> x);
/// x in decimals for a reader: 9 significant digits, no trailing zeros ("0.5", "-1.41421356", "1e-12").
std::string decimal_text(double x);
std::vector<double> approximations(std::span<const ExactNumber> x);

/// The simplest rational in [lo, hi] (lo ≤ hi): smallest denominator, then smallest |numerator|,
/// by continued fractions in exact arithmetic. Falls back to `lo` (as a double) if that rational
/// does not fit in 64-bit integers.
ExactNumber simplest_rational_between(double lo, double hi);

/// Both sides of one inequality, decided exactly.
struct ExactSides {
  std::string name;
  bool by_construction = false;  ///< an equality that holds by the choice of coordinates
  std::string lhs, rhs;          ///< exact values: "p/q", or (algebraic claims) a decimal prefixed with "~"
  double lhs_approx = 0.0, rhs_approx = 0.0;
  bool holds = false;  ///< lhs ≤ rhs (lhs = rhs when by_construction), decided exactly
};

struct ExactEvaluation {
  bool in_domain = false;        ///< every coordinate lies in its variable's interval (exactly)
  bool hypotheses_hold = false;  ///< in_domain and every hypothesis holds exactly
  bool violated = false;         ///< the conclusion fails exactly (lhs > rhs)
  double violation = 0.0;        ///< nearest double to conclusion.lhs − conclusion.rhs
  std::string violation_exact;   ///< its exact value ("p/q"), or "~decimal" when algebraic
  bool algebraic = false;        ///< values involve √: printed as decimals, signs still decided exactly
  std::vector<ExactSides> hypotheses;
  ExactSides conclusion;
  std::vector<std::pair<std::string, std::string>> quantities;  ///< name → "(x, y)" in exact rationals
  /// The same points in decimals, for reading at a glance: each coordinate's nearest double printed
  /// with 9 significant digits (decimal_text). The exact values above are the witness.
  std::vector<std::pair<std::string, std::string>> quantities_decimal;
  std::vector<std::string> coordinates;  ///< the coordinates, exactly

  /// A counterexample: hypotheses hold and the conclusion fails, both exactly.
  bool counterexample() const { return hypotheses_hold && violated; }
};

/// The claim evaluated exactly at `x` (claim_dimension(claim.id) coordinates).
ExactEvaluation evaluate_exactly(const Claim& claim, std::span<const ExactNumber> x);
ExactEvaluation evaluate_exactly(const Claim& claim, std::span<const double> x);

/// Theorem 6's Markov step on one two-point distribution of r = ‖e‖, exactly: r ∈ {a, b} with
/// P(r = b) = q, where b is given and a, q are solved exactly from E r = m1, E r² = m2 (so the
/// moments match exactly). Γ₁(r) = k_b r + wα(r² + 4Rr), z* = (2/η)·E Γ₁ (the smallest z that (5.17) admits).
struct ExactTwoPointTail {
  bool valid = false;  ///< a ≥ 0, a < b and 0 ≤ q ≤ 1 (a distribution with the moments exists)
  std::string a, q;    ///< exact values
  double a_approx = 0.0, q_approx = 0.0;
  std::string probability;  ///< P(Γ₁ > z*) exactly
  double probability_approx = 0.0;
  bool exceeds_bound = false;  ///< P(Γ₁ > z*) > `bound` exactly
};
ExactTwoPointTail exact_two_point_tail(const ConditionParams<double>& c, double m1, double m2, double b, double bound);

}  // namespace relsafe::verify
