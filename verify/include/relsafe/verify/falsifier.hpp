#pragma once
/// @file falsifier.hpp
/// Adversarial search for counterexamples: for a claim "hypotheses ⇒ conclusion", maximize the
/// conclusion's violation subject to the hypotheses over the claim's domain, then re-check the best
/// witnesses exactly (exact.hpp).
///
/// Search (budgeted in claim evaluations, seeded, deterministic):
///   1. DIRECT-L (NLopt GN_DIRECT_L, deterministic) on a penalty merit violation − μΣmax(0, g_i)²;
///   2. ISRES (GN_ISRES) with the hypotheses as nonlinear inequality constraints;
///   3. MLSL on a low-discrepancy sequence (G_MLSL_LDS) with L-BFGS local searches on the merit;
///   4. multi-start SLSQP (LD_SLSQP) with the hypotheses as constraints, from the best points so
///      far and from seeded uniform starts;
///   5. refinement of the best candidates with Ipopt (exact first and second derivatives, only for
///      claims whose functions are smooth) and SLSQP with slightly tightened constraints;
///   6. exact re-check of the candidates, best first.
/// Derivatives are exact (forward-mode dual numbers through the same templated claim functions).
///
/// Verdicts: `falsified` only with a witness that passed the exact re-check; otherwise
/// `no_violation_found` — never "true". The budget running out is the normal end of a search. An
/// optional wall-clock deadline (deadline.hpp) is a safety net: it stops the search early, and the
/// result says so (stopped_by "time budget"); the verdict rules stay the same.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "relsafe/sim/params.hpp"
#include "relsafe/verify/claims.hpp"
#include "relsafe/verify/deadline.hpp"
#include "relsafe/verify/exact.hpp"
#include "relsafe/verify/markov.hpp"

namespace relsafe::verify {

enum class Verdict { falsified, no_violation_found };
std::string_view verdict_name(Verdict v);  ///< "falsified", "no_violation_found"

struct FalsifierOptions {
  long budget = 20000;     ///< claim evaluations per claim (double or with derivatives; each counts 1)
  std::uint64_t seed = 1;  ///< claim k of all_claim_ids(), robot i uses run_seed(seed, 2k + i − 1)
  int threads = 0;         ///< falsify_claims: workers (0: all cores); results do not depend on it
  bool stop_at_first_counterexample = false;  ///< return as soon as one witness passes the exact check
  bool use_ipopt = true;                      ///< Ipopt refinement of smooth claims
  std::optional<Mat2> covariance;  ///< thm6.markov: the estimate's position covariance (else the set's moments)
  Deadline deadline;               ///< wall-clock safety net (none by default), shared by every claim of falsify_claims
  std::function<void(int done, int total)> progress;  ///< falsify_claims: after each claim (serialized)
  /// falsify_claims: when set and true, no further claim is started (the claims under way finish), for a
  /// caller that interrupts the call and discards the incomplete results (the Python module's Ctrl-C).
  const std::atomic<bool>* stop = nullptr;
};

/// Sup of |h(p) − h(q)| / ‖p − q‖^k over D with ‖p − q‖ ≥ δ, for decreasing δ (Lipschitz claims):
/// a lower bound on every valid γ_h of that form, and whether it grows without bound as δ → 0.
struct LipschitzEstimate {
  std::vector<double> separations;   ///< δ
  std::vector<double> ratios;        ///< largest ratio found at each δ (witness checked exactly)
  double tightest = 0.0;             ///< ratios.back(): γ_h must be at least this
  bool grows_without_bound = false;  ///< ratio ~ 1/δ over the last decades: no finite γ_h of this form
};

struct ClaimResult {
  ClaimId id = ClaimId::cor1_boundary;
  int robot = 1;
  Verdict verdict = Verdict::no_violation_found;
  /// Largest violation: of the exact-checked counterexample (falsified), or the largest at a point
  /// whose hypotheses hold exactly (no violation found; ≤ 0). Empty when no point satisfying the
  /// hypotheses was found.
  std::optional<double> max_violation;
  bool max_violation_is_exact = false;   ///< computed in exact arithmetic at the witness
  std::vector<ExactNumber> witness;      ///< coordinates of that point
  std::optional<ExactEvaluation> exact;  ///< its exact evaluation (sides of every inequality)
  long evaluations = 0;                  ///< claim evaluations used (double and derivative)
  long exact_checks = 0;
  double seconds = 0.0;
  std::string found_by;  ///< strategy that produced the witness
  /// Why the search ended: "evaluation budget" (normal), "time budget" (the deadline passed first),
  /// "first counterexample" (stop_at_first_counterexample), "closed form" (thm6.markov).
  std::string stopped_by;
  std::uint64_t seed = 0;                             ///< this claim's derived seed
  std::optional<MarkovReport> markov;                 ///< thm6.markov
  std::optional<ExactTwoPointTail> markov_exact;      ///< thm6.markov: the extremal two-point law, exactly
  std::optional<LipschitzEstimate> tightest_gamma_h;  ///< lipschitz.*
  std::string note;
};

/// Searches one claim.
ClaimResult falsify(const Claim& claim, const FalsifierOptions& opt);

/// The claims `ids` (every robot of distinct_robots(ps)) of a parameter set, in parallel; results
/// in the order of `ids`, robot 1 first; identical for every thread count.
std::vector<ClaimResult> falsify_claims(const ParameterSet& ps, std::span<const ClaimId> ids,
                                        const FalsifierOptions& opt);

/// The derived seed of claim `id` for robot `robot`.
std::uint64_t claim_seed(std::uint64_t seed, ClaimId id, int robot);

// ---- building blocks, reused by the counterexample builder ----

/// Local maximization of the violation with SLSQP from x0, coordinates with `fixed[i]` held at x0[i];
/// the hypotheses tightened by `margin` × (1 + |lhs| + |rhs|) at x0. Returns the best point whose
/// hypotheses hold in double (x0 itself if none is better). `evaluations` is incremented.
std::vector<double> maximize_violation_locally(const Claim& claim, std::span<const double> x0,
                                               std::span<const bool> fixed, double margin, long max_evaluations,
                                               long& evaluations, const Deadline& deadline = {});

}  // namespace relsafe::verify
