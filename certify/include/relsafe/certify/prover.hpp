#pragma once
/// @file prover.hpp
/// Interval branch-and-bound prover for a pointwise claim of verify/claims.hpp: "for every x in the
/// claim's box, hypotheses(x) ⇒ conclusion(x)". The claim's own templated function
/// (verify::evaluate_claim) is evaluated on sub-boxes in the sound `Interval` type; a sub-box is
///   - discharged when some hypothesis certainly fails on it (no point of it satisfies them all), or
///     when the conclusion certainly holds on it;
///   - a counterexample box when every hypothesis certainly holds and the conclusion certainly fails:
///     its midpoint goes through verify's exact re-check and, if it passes, is the witness;
///   - split in two along its widest coordinate (relative to the claim's domain) otherwise.
/// The claim is `proved` only when every sub-box of the domain was discharged. Boxes are processed
/// depth first in a fixed order, so the result depends on the budget in boxes and never on timing or
/// on the number of threads — unless the optional wall-clock budget stops the search first.
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "relsafe/certify/interval.hpp"
#include "relsafe/certify/interval_dual.hpp"

#include "relsafe/verify/claims.hpp"
#include "relsafe/verify/exact.hpp"

namespace relsafe::certify {

enum class ProofStatus { proved, falsified, unknown };
std::string_view proof_status_name(ProofStatus s);  ///< "proved", "falsified", "unknown"

struct ProverOptions {
  long max_boxes = 4'000'000;        ///< sub-boxes examined (the deterministic budget)
  double max_seconds = 0.0;          ///< wall-clock budget; 0 = none (results then never depend on timing)
  double min_relative_width = 1e-9;  ///< a box narrower than this (relative to the domain) is not split further
  /// Prove the stronger claim "hypotheses ⇒ violation ≤ −required_margin" (a certified margin). The
  /// search stops early ("margin not met") at a box where the hypotheses certainly hold and the
  /// violation may exceed −required_margin: the stronger claim is then not provable as stated, and the
  /// result is `unknown` (with no margin) even when that box was the last one.
  double required_margin = 0.0;
};

struct ProverResult {
  ProofStatus status = ProofStatus::unknown;
  /// proved: a sound lower bound on the margin, −sup(conclusion.lhs − conclusion.rhs) over the points
  /// that satisfy the hypotheses (≥ 0). Not set otherwise.
  std::optional<double> certified_margin;
  double coverage = 0.0;        ///< fraction of the domain's volume decided (1 when proved)
  long boxes = 0;               ///< sub-boxes examined
  long discharged_by_hypotheses = 0, discharged_by_conclusion = 0, undecided_branches = 0;
  std::vector<verify::ExactNumber> witness;          ///< falsified: the exact-checked point
  std::optional<verify::ExactEvaluation> exact;      ///< falsified: its exact evaluation
  std::string stopped_by;       ///< "complete", "box budget", "time budget", "resolution limit"
  double seconds = 0.0;
};

/// Runs the branch and bound on `claim` (any pointwise claim; not thm6.markov).
ProverResult prove(const verify::Claim& claim, const ProverOptions& opt = {});

/// The same branch and bound on any "hypotheses ⇒ conclusion" over a box, given as the interval
/// evaluation of its sides (a templated formula instantiated for Interval) and a rigorous check of a
/// candidate witness. Used for the QP-feasibility claims (feasibility.hpp).
struct BoxProblem {
  std::vector<double> lo, hi;            ///< the domain
  std::vector<double> cuts_of_first;     ///< split coordinate 0 at these values first (branch points)
  std::function<verify::ClaimValues<Interval>(const Interval* x)> evaluate;  ///< runs under a RoundingGuard
  /// Optional: the same formula over interval derivatives, for the mean-value form (runs under the guard).
  std::function<verify::ClaimValues<detail::IntervalDual>(const detail::IntervalDual* x)> evaluate_gradient;
  /// Re-checks a candidate counterexample (called in round-to-nearest): fills the exact evaluation and
  /// returns true when the point is a counterexample.
  std::function<bool(std::span<const double> x, std::optional<verify::ExactEvaluation>& exact)> confirm;
  /// How to choose the coordinate to split: empty = by smear (width × |gradient|, from the mean-value
  /// form), else the coordinate of largest width × split_scale[i] (e.g. metres per unit of the coordinate).
  std::vector<double> split_scale;
  /// False for a relaxation (a box that violates it proves nothing): such boxes are split, never confirmed.
  bool can_falsify = true;
};
ProverResult prove(const BoxProblem& problem, const ProverOptions& opt = {});

/// The claim's sides enclosed on one box (lo[i], hi[i]), natural ∩ mean-value form — for tests and reports. Throws
/// UndecidedBranch (interval.hpp) when the box straddles a branch of the formula.
struct BoxEnclosure {
  std::vector<std::pair<double, double>> hypothesis_slack;  ///< lhs − rhs of each hypothesis
  std::pair<double, double> violation;                      ///< conclusion.lhs − conclusion.rhs
};
BoxEnclosure enclose(const verify::Claim& claim, const std::vector<double>& lo, const std::vector<double>& hi);

}  // namespace relsafe::certify
