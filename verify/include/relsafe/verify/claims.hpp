#pragma once
/// @file claims.hpp
/// Claims as data: for a parameter set and a robot, each claim id of DESIGN.md becomes a `Claim` —
/// its statement in words with the thesis's equation numbers, its coordinates and their domains,
/// its hypotheses and conclusion (names and both sides, from the templated functions of
/// claim_functions.hpp) and the constants it is evaluated with. The falsifier, the exact re-check,
/// the counterexample builder and (later) the prover all read a claim through this one object.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "relsafe/sim/params.hpp"
#include "relsafe/verify/claim_functions.hpp"

namespace relsafe::verify {

/// Every claim id this module decides, in the order of DESIGN.md.
std::span<const ClaimId> all_claim_ids();
/// "lipschitz.linear, lipschitz.squared, ..." for messages.
std::string claim_list();
/// The exact re-check needs square roots (prop1's ‖p̂‖, lipschitz.linear's ‖p − q‖).
bool claim_needs_sqrt(ClaimId id);
/// Hypotheses and conclusion are smooth (C²) functions of the coordinates: Ipopt may refine.
bool claim_is_smooth(ClaimId id);

/// One coordinate of a claim and its domain (an interval; the other constraints are hypotheses).
struct Variable {
  std::string name;  ///< e.g. "p_hat.x", "c" (circle chart)
  double lo = 0.0, hi = 0.0;
  std::string meaning;  ///< what the interval encodes
};

struct HypothesisInfo {
  std::string name;
  bool by_construction = false;  ///< holds identically by the choice of coordinates (not searched over)
};

struct Claim {
  ClaimId id = ClaimId::cor1_boundary;
  int robot = 1;                    ///< whose share w_i and bound γ_i (1 or 2)
  std::string parameter_set;        ///< name of the set it was built from
  std::string statement;            ///< words, with the thesis's equation numbers
  std::vector<Variable> variables;  ///< coordinates x (empty for thm6.markov)
  std::vector<HypothesisInfo> hypotheses;
  std::string conclusion;
  std::vector<std::string> quantity_names;  ///< the named points of an instance ("p_hat", "e", "p", "v")
  std::vector<std::string> domain_notes;    ///< constraints carried by the coordinate intervals
  ClaimConstants<double> constants{};
  ClaimOptions options{};
};

/// True when YAML text is a scenario (a map with `params` and `robots` or `swarm`), not a parameter set.
bool is_scenario_text(const std::string& text);
/// A parameter-set file, or a scenario file (the set it embeds or references: both share one
/// schema). Validated as by load_parameter_set / load_scenario (`checks` apply to a parameter-set
/// file); throws InputError.
ParameterSet load_parameter_set_or_scenario(const std::string& path, const ParameterSetChecks& checks = {});
/// The distinct shares w_ij (ascending) of a swarm scenario that lists `shares:` (pair_share over every
/// pair); empty for a parameter-set file or a scenario without `shares:`.
std::vector<double> scenario_pair_shares(const std::string& path);

/// The claim `id` for robot `robot` (1 or 2) of the parameter set. Coordinates: see claim_functions.hpp
/// (boundary form [c, e, v], everywhere form [p̂, e, v], inclusion [p̂, e], Lipschitz [p, q]); v ranges
/// over U_ad ∩ [−k_b, k_b]², e over [−r, r]², points over [−ρ_max, ρ_max]².
Claim make_claim(ClaimId id, const ParameterSet& ps, int robot = 1, const ClaimOptions& options = {});

/// The constants of `make_claim` (robot's condition params; error radius γ_i, or M for thm5).
ClaimConstants<double> claim_constants(ClaimId id, const ParameterSet& ps, int robot);

/// Robots whose claims differ: {1} when w_1 = w_2 and γ_1 = γ_2, else {1, 2}.
std::vector<int> distinct_robots(const ParameterSet& ps);

/// The largest speed in U_ad ∩ {‖v‖ ≤ k_b}: min(k_b, the box's farthest corner), rounded up (activation.range).
double largest_admissible_speed(const ParameterSet& ps);

/// The worst range error ε of activation.range: how much the smallest measured range may exceed the true
/// centre distance — the range noise's bound (uniform: its half-width; Gaussian: 3σ, not a bound) plus the
/// tags' lever (how much the smallest true tag-to-tag range may exceed the centre distance).
struct ActivationRangeError {
  double noise = 0.0, lever = 0.0, total = 0.0;
  bool bounded = true;  ///< false for Gaussian noise (3σ stands in)
  std::string noise_text, lever_text;
};
ActivationRangeError activation_range_error(const ParameterSet& ps);

/// Theorem 5's inclusion (4.11) along a decaying ISS bound. A set with Ṁ < 0 < M is read as Remark 3's
/// form Ṁ = −λM for all t, i.e. M(t) = M e^{−λt} with λ = −Ṁ/M. With M_δ1 = M_δ2 = M(t) the inclusion
/// holds exactly when M(t)(2γ_h − 1) ≥ 4R — the worst point is p̂ on ‖p̂‖² = 4R² + 2γ_h M², p = p̂ shrunk
/// by M, which needs (‖p̂‖ − M)² ≥ 4R² (for γ_h = 2ρ_max: M ≥ 4R/(4ρ_max − 1)); the squared margin
/// 2γ_h M² shrinks faster than the error M. So it first fails at t* = ln(M(2γ_h − 1)/(4R))/λ
/// (0 when it fails from the start; the worst point lies in D while 4R² + 2γ_h M(t*)² ≤ ρ_max²).
struct InclusionOverDecay {
  double lambda = 0.0;        ///< decay rate −Ṁ/M, 1/s
  double M_threshold = 0.0;   ///< 4R/(2γ_h − 1): the inclusion fails once M(t) < this (+∞ when 2γ_h ≤ 1)
  double failure_time = 0.0;  ///< t*, s
};
/// Not set unless Ṁ < 0 < M.
std::optional<InclusionOverDecay> thm5_inclusion_over_decay(const ParameterSet& ps);

/// The claim evaluated in double at coordinates x (size claim_dimension).
ClaimValues<double> evaluate(const Claim& claim, std::span<const double> x);

/// Named, flattened values of an instance for reports: the coordinates, then each quantity's x and y
/// ("p_hat.x", ...). Pairs (name, value).
std::vector<std::pair<std::string, double>> named_values(const Claim& claim, std::span<const double> x);

}  // namespace relsafe::verify
