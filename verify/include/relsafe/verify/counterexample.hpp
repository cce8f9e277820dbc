#pragma once
/// @file counterexample.hpp
/// Counterexamples like Example 1 (§4.1): a falsified claim's witness simplified to small exact
/// rationals (estimate, truth, input, both sides of every inequality), and its replay as a short
/// two-robot simulation showing the consequence.
///
/// Simplification keeps the witness a counterexample at every step: coordinate by coordinate it
/// snaps the value to the simplest rational in a shrinking interval around it, re-maximizes the
/// violation over the coordinates not yet snapped (SLSQP), and accepts the snap only if the exact
/// re-check still finds a counterexample with at least `keep_fraction` of the violation.
#include <string>
#include <vector>

#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/verify/falsifier.hpp"

namespace relsafe::verify {

struct CounterexampleOptions {
  FalsifierOptions search{};     ///< the search that finds the witness (budget, seed)
  double keep_fraction = 0.5;    ///< a simplification must keep this fraction of the violation
  long simplify_budget = 40000;  ///< claim evaluations for the re-maximizations
};

struct Counterexample {
  Claim claim;                       ///< the claim searched (everywhere form: with p ∈ C, see below)
  bool found = false;                ///< an exact-checked counterexample exists
  ClaimResult search;                ///< the falsifier's result (largest violation, unsimplified)
  std::vector<ExactNumber> witness;  ///< simplified coordinates
  ExactEvaluation exact;             ///< the exact evaluation at `witness`
  /// Everywhere form: the search first adds the hypothesis p ∈ C (a counterexample of the restricted
  /// claim is one of the claim, and it can be replayed from a safe start); false if it fell back.
  bool truth_in_safe_set = false;
  long simplify_evaluations = 0;
  std::string note;
};

/// Searches `id` on robot `robot` of the set and simplifies the witness.
Counterexample build_counterexample(ClaimId id, const ParameterSet& ps, int robot, const CounterexampleOptions& opt);

/// The readable instance: parameter values, the named points, every hypothesis and the conclusion
/// with both sides in exact numbers (plain text, one item per line).
std::string describe(const Counterexample& cx, const ParameterSet& ps);

struct ReplayOptions {
  double duration = 3.0;  ///< s
  double Ts = 0.02;       ///< s
};

/// One step of a replay, robot by robot (index 0 = robot 1).
struct ReplayRow {
  double t = 0.0;
  double distance = 0.0;                        ///< true ‖p‖
  std::array<double, 2> boundary_value{};       ///< true pᵀv: must be ≤ 0 on ‖p‖ = 2R (4.19)
  std::array<double, 2> cor1_rhs{};             ///< true wα(‖p‖² − 4R²): (4.5) asks pᵀv ≤ this
  std::array<double, 2> estimate_constraint{};  ///< aᵀv − b of the family at the estimate (≤ 0 admitted)
  std::array<Vec2, 2> v{};                      ///< applied body-frame velocities
  std::array<Vec2, 2> position{};               ///< world positions
};

struct ReplayResult {
  Scenario scenario;          ///< the two-robot scenario built from the witness
  std::string scenario_yaml;  ///< the same scenario as a file `relsafe simulate` accepts
  double start_scale = 1.0;   ///< the witness's p was scaled by this so the robots start ≥ 2R apart
  std::vector<ReplayRow> rows;
  double min_distance = 0.0;
  double time_below_2R = -1.0;      ///< first time the true distance is < 2R (−1: never)
  double max_boundary_value = 0.0;  ///< max over steps with ‖p‖ ≤ 2R(1 + 1e-6) of pᵀv (> 0: (4.19) fails)
  bool boundary_condition_failed = false;
  bool collision = false;
  std::string summary;  ///< one paragraph in words
};

/// Robot 1 at the origin heading 0, robot 2 at p heading π (so both see the other at p in their own
/// frame), both with the constant estimation error e (estimator kind `offset`: p̂ = p − e), the
/// claim's family as filter, and a nominal proportional controller whose reference is the witness's
/// v at the start. No noise.
ReplayResult replay_counterexample(const Counterexample& cx, const ParameterSet& ps, const ReplayOptions& opt = {});

/// The parameter set as YAML with the keys of DESIGN.md (range noise replaced by `none` if asked).
std::string parameter_set_yaml(const ParameterSet& ps, bool without_range_noise);

}  // namespace relsafe::verify
