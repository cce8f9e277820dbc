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

/// The proof a complete pass found, as it ran (ProverOptions::record): the tree of splits of the domain
/// (node 0 is the domain; a split node halves its box at `at` along `coordinate`, its low part first) and,
/// per leaf in the order they were decided (depth first, low part first), how it was discharged. Written
/// by proof_export.hpp; re-validated in exact arithmetic by relsafe::proofcheck.
struct ProofLeaf {
  int node = 0;
  int hypothesis = -1;      ///< index of the hypothesis certainly violated on the box; −1: the conclusion holds
  bool mean_value = false;  ///< decided by natural ∩ mean-value enclosures (else the natural one alone)
  double bound = 0.0;       ///< hypothesis: lower bound of its slack (> 0); conclusion: upper bound of the violation
  std::optional<double> lambda;  ///< the multiplier of the duality step (lagrangian.hpp), when one was used
};
struct ProofNode {
  int coordinate = -1;  ///< −1: a leaf
  double at = 0.0;
  int low = -1, high = -1, leaf = -1;
};
struct ProofRecord {
  std::vector<double> lo, hi;  ///< the domain
  std::vector<ProofNode> nodes;
  std::vector<ProofLeaf> leaves;
};

struct ProverOptions {
  long max_boxes = 4'000'000;        ///< sub-boxes examined (the deterministic budget)
  double max_seconds = 0.0;          ///< wall-clock budget; 0 = none (results then never depend on timing)
  double min_relative_width = 1e-9;  ///< a box narrower than this (relative to the domain) is not split further
  /// Prove the stronger claim "hypotheses ⇒ violation ≤ −required_margin" (a certified margin). The
  /// search stops early ("margin not met") at a box where the hypotheses certainly hold and the
  /// violation may exceed −required_margin: the stronger claim is then not provable as stated, and the
  /// result is `unknown` (with no margin) even when that box was the last one.
  double required_margin = 0.0;
  /// With a required margin > 0: when the pass cannot finish at that margin (its box budget spent, or a
  /// margin not met), it goes on with the same tree at margin 0 and a fresh budget of max_boxes boxes,
  /// instead of giving up. With BoxProblem::attained_violation, "margin not met" at a box narrower than
  /// 10⁻⁴ of the domain needs a point of the box that attains less than the margin; without one the box
  /// is split on (its enclosure is merely loose), down to 10⁻⁷. The boxes already discharged keep their
  /// bounds (≤ −required_margin ≤ 0), so a completed pass proves the claim as stated;
  /// ProverResult::required_margin says which margin it met.
  bool fall_back_to_zero_margin = false;
  /// When set, the pass records its split tree and every decided box here (cleared first); the record is
  /// a proof when the result is `proved`. Null (the default): nothing is recorded.
  ProofRecord* record = nullptr;
};

struct ProverResult {
  ProofStatus status = ProofStatus::unknown;
  /// proved: a sound lower bound on the margin, −sup(conclusion.lhs − conclusion.rhs) over the points
  /// that satisfy the hypotheses (≥ 0). Not set otherwise.
  std::optional<double> certified_margin;
  double coverage = 0.0;  ///< fraction of the domain's volume decided (1 when proved)
  long boxes = 0;         ///< sub-boxes examined
  long discharged_by_hypotheses = 0, discharged_by_conclusion = 0, undecided_branches = 0;
  std::vector<verify::ExactNumber> witness;      ///< falsified: the exact-checked point
  std::optional<verify::ExactEvaluation> exact;  ///< falsified: its exact evaluation
  std::string stopped_by;                        ///< "complete", "box budget", "time budget", "resolution limit"
  /// The margin every discharged box met: ProverOptions::required_margin, or 0 after a fall-back to it.
  double required_margin = 0.0;
  bool fell_back = false;  ///< the pass went on at margin 0 (ProverOptions::fall_back_to_zero_margin)
  double seconds = 0.0;
};

/// Runs the branch and bound on `claim` (any pointwise claim; not thm6.markov).
ProverResult prove(const verify::Claim& claim, const ProverOptions& opt = {});

/// The same branch and bound on any "hypotheses ⇒ conclusion" over a box, given as the interval
/// evaluation of its sides (a templated formula instantiated for Interval) and a rigorous check of a
/// candidate witness. Used for the QP-feasibility claims (feasibility.hpp).
struct BoxProblem {
  std::vector<double> lo, hi;         ///< the domain
  std::vector<double> cuts_of_first;  ///< split coordinate 0 at these values first (branch points)
  std::function<verify::ClaimValues<Interval>(const Interval* x)> evaluate;  ///< runs under a RoundingGuard
  /// Optional: the same formula over interval derivatives, for the mean-value form (runs under the guard).
  std::function<verify::ClaimValues<detail::IntervalDual>(const detail::IntervalDual* x)> evaluate_gradient;
  /// Re-checks a candidate counterexample (called in round-to-nearest): fills the exact evaluation and
  /// returns true when the point is a counterexample.
  std::function<bool(std::span<const double> x, std::optional<verify::ExactEvaluation>& exact)> confirm;
  /// How to choose the coordinate to split: empty = by smear (width × |gradient|, from the mean-value
  /// form), else the coordinate of largest width × split_scale[i] (e.g. metres per unit of the coordinate).
  std::vector<double> split_scale;
  /// Optional: the multiplier λ of the duality step the last evaluation used (recorded in proofs).
  std::function<double()> multiplier;
  /// False for a relaxation (a box that violates it proves nothing): such boxes are split, never confirmed.
  bool can_falsify = true;
  /// Optional, for a relaxation: a sound lower bound of the claim's own violation at some point whose
  /// position part is y and that certainly satisfies the hypotheses of the claim and of the relaxation
  /// (−∞ when none is found); runs under the RoundingGuard. Every enclosure of the relaxation on a box
  /// containing y is at least that value, so a larger one than −m proves that no pass at margin m can finish.
  std::function<double(const double* y)> attained_violation;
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
