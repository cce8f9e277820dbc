#pragma once
#include <algorithm>
/// @file scenario.hpp
/// A simulation scenario: a parameter set plus the robots' tasks, the controller, the estimator, the
/// noises and disturbances, the filter family, the horizon and the seed — and optional variants
/// (named sets of overrides, e.g. Corollary 1 vs Proposition 2) run side by side.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "relsafe/core/ekf.hpp"
#include "relsafe/sim/params.hpp"
#include "relsafe/core/twin_ekf.hpp"

namespace relsafe {

/// `twin`: the mirror twin (mirror_twin.hpp) of a `sampled` draw — a planted wrong-basin start.
enum class InitialEstimate { truth, scaled, sampled, twin };

/// How each robot's relative estimate is produced: its EKF (§4.4), or `offset`, the truth plus a constant
/// error fixed in the robot's own frame (no filter; used to replay a counterexample's estimation error),
/// or `twin_ekf`, the twin-aware bank of two EKFs (twin_ekf.hpp, docs/trust.md).
enum class EstimatorKind { ekf, offset, twin_ekf };
/// "ekf", "offset", "twin_ekf" (the scenario key estimator.kind).
inline const char* estimator_kind_name(EstimatorKind k) {
  switch (k) {
    case EstimatorKind::ekf: return "ekf";
    case EstimatorKind::offset: return "offset";
    case EstimatorKind::twin_ekf: return "twin_ekf";
  }
  return "unknown";
}

struct EstimatorSettings {
  EstimatorKind kind = EstimatorKind::ekf;
  /// `offset` only: e_i = p − p̂ (§4.3) of robot i in its own frame, so p̂ = p − e_i and ψ̂ = ψ.
  std::array<Vec2, 2> offset_error{Vec2::Zero(), Vec2::Zero()};
  double Ts = 0.25;  ///< sample period of the loop and the EKF (§4.4: 0.25 s)
  EkfConfig ekf{};
  TwinEkfConfig twin{};              ///< `twin_ekf` only: hypothesis weights (estimator.twin)
  Mat3 P0 = 0.1 * Mat3::Identity();  ///< P̂_{0/−1} (§4.4: 0.1·I_3)
  InitialEstimate init = InitialEstimate::sampled;
  double init_scale = 0.9;  ///< x̂_0 = scale·x_0 for `scaled` (§4.4.1)
};

struct NoiseSettings {
  NoiseModel velocity_linear = NoiseModel::uniform(0.05);   ///< on each component of ũ's v (§4.4)
  NoiseModel velocity_angular = NoiseModel::uniform(0.05);  ///< on ũ's ω
  NoiseModel position_feedback = NoiseModel::none();        ///< on p_i^g fed to the nominal controller (§5.2)
};

/// Additive velocity disturbance amplitude·sin(frequency·k·T_s) on both axes of each robot's body
/// frame (§4.4.3: 0.3 sin(2kT_s) m/s). Not modelled by the EKF.
struct DisturbanceSettings {
  double amplitude = 0.0;
  double frequency = 2.0;
};

struct FilterSettings {
  Family family = Family::cor1;
  double activation_range = 2.0;  ///< m, against the smallest measured range (§4.4)
  double iss_decay = 0.0;         ///< Thm 5: M(t) = M·e^{−decay·t}, Ṁ = −decay·M(t) when > 0
  double moment_inflation = 1.0;  ///< Thm 6: κ in E‖e‖² ≈ κ tr P_pp, E‖e‖ ≤ √(κ tr P_pp) (docs/trust.md)
  /// The sampled-data variant: the family's gain α is replaced by sampled_data_alpha(α, T_s), which makes
  /// its `<family>.sampled` claim hold at the loop's T_s wherever its `.everywhere` claim holds.
  bool sampled_data = false;
};

/// The sampled-data gain α_sd = min(α, 1/(2T_s)) (docs/theory.md, "Safety between samples"): with it the
/// family's ḣ ≥ −2α_sd h gives h(t + T_s) ≥ (1 − 2α_sd T_s) h(t) ≥ 0 over each held step — the
/// discrete-time CBF condition with decay 2α_sd T_s ≤ 1 (Agrawal & Sreenath 2017).
inline double sampled_data_alpha(double alpha, double Ts) { return std::min(alpha, 1.0 / (2.0 * Ts)); }

/// How a robot moves: holonomic (the filtered body velocity is applied as is) or a unicycle whose point
/// `offset` l ahead of the wheel axis is filtered (unicycle.hpp; docs/swarm.md, "Differential-drive robots").
enum class RobotModelKind { holonomic, unicycle };
struct RobotModel {
  RobotModelKind kind = RobotModelKind::holonomic;
  double offset = 0.0;  ///< l > 0 for a unicycle, 0 for a holonomic robot
};

/// Robot i's share w_ij of the barrier of the pair (i, j) (indices 0-based), when the scenario lists it.
struct PairShare {
  int i = 0, j = 1;
  double w_ij = 0.5;  ///< and w_ji = 1 − w_ij
};

/// The swarm side of a scenario (docs/swarm.md): who senses whom, the robots' tags, models and shares,
/// and the deadlock rule. With two robots and the defaults, the two-robot simulation of the thesis.
struct SwarmSettings {
  double sensing_range = std::numeric_limits<double>::infinity();  ///< m; a pair farther apart has no estimator
  std::vector<TagMatrix> tags;    ///< robot i's own tags (resolved at load: its `tags:` or the set's rule)
  std::vector<RobotModel> model;  ///< per robot
  std::vector<PairShare> shares;  ///< pairs whose shares differ from the default rule (pair_share)
  /// A deadlock: a robot farther than the goal tolerance from its goal whose goal distance has not
  /// decreased by `deadlock_progress` (m) over `deadlock_time` (s).
  double deadlock_progress = 0.1;
  double deadlock_time = 20.0;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source;
  std::string variant;  ///< name of the variant this instance is ("" when the scenario has none)
  ParameterSet params;
  std::vector<Pose2> start = std::vector<Pose2>(2);          ///< one per robot (N >= 2), world frame
  std::vector<RobotTask> tasks = std::vector<RobotTask>(2);  ///< one per robot
  double start_jitter = 0.0;  ///< uniform ±jitter (m) on each start coordinate, per run (seeded)
  ControllerConfig controller{};
  EstimatorSettings estimator{};
  NoiseSettings noise{};
  DisturbanceSettings disturbance{};
  FilterSettings filter{};
  SwarmSettings swarm{};
  double duration = 150.0;       ///< s
  double goal_tolerance = 0.25;  ///< m, final distance to goal for `reached_goal`
  int runs = 1;
  std::uint64_t seed = 1;
};

/// Number of robots N.
inline int robot_count(const Scenario& sc) { return static_cast<int>(sc.start.size()); }
/// Which of the parameter set's two robot entries (safety.gamma, sensors.tags1/tags2) robot i takes:
/// robot 1, 3, 5, ... (1-based) the first, robot 2, 4, ... the second — with two robots, each its own.
inline int parameter_role(int robot) { return robot % 2; }
/// Robot i's own tags: its entry of swarm.tags, or (a scenario built in code without one) the parameter
/// set's by parameter_role.
inline const TagMatrix& robot_tags(const Scenario& sc, int i) {
  if (static_cast<std::size_t>(i) < sc.swarm.tags.size()) return sc.swarm.tags[static_cast<std::size_t>(i)];
  return parameter_role(i) == 0 ? sc.params.tags1 : sc.params.tags2;
}
/// Robot i's model (holonomic unless swarm.model says otherwise).
inline RobotModel robot_model(const Scenario& sc, int i) {
  return static_cast<std::size_t>(i) < sc.swarm.model.size() ? sc.swarm.model[static_cast<std::size_t>(i)]
                                                             : RobotModel{};
}
/// Robot i's view of the tags it ranges with robot j: its own tags, then j's (TagLayout's order).
inline TagLayout pair_layout(const Scenario& sc, int i, int j) {
  return TagLayout{robot_tags(sc, i), robot_tags(sc, j)};
}
/// w_ij, robot i's share of the pair (i, j)'s barrier: the scenario's `shares:` entry of the pair, else
/// safety.w of the parameter set, its first entry for the robot of the lower index (the two-robot case:
/// each robot its own entry).
double pair_share(const Scenario& sc, int i, int j);

/// Most steps of one simulated run (duration / Ts): a run records every step.
inline constexpr long long kMaxStepsPerRun = 10'000'000;

struct ScenarioLoadOptions {
  std::vector<std::string> overrides;  ///< "dotted.key=yaml-value", applied after the variant's own
  std::string filter;                  ///< when set: overrides filter.family, and drops variants that set it
  std::string only_variant;            ///< when set: keep this variant only
};

/// Loads a scenario file and expands its variants (one Scenario per variant, or one if none).
/// Throws InputError naming the file and the key.
std::vector<Scenario> load_scenario(const std::string& path, const ScenarioLoadOptions& opt = {});
/// The same for scenario text; `path` names it in messages and locates a referenced parameter-set file
/// (`params: FILE` is relative to the directory of `path`).
std::vector<Scenario> parse_scenario(const std::string& yaml_text, const std::string& path,
                                     const ScenarioLoadOptions& opt = {});

}  // namespace relsafe
