#pragma once
/// @file simulator.hpp
/// Closed-loop simulation of N >= 2 robots, decentralized as in the thesis: each robot keeps one relative
/// estimator per neighbour within its sensing range, on its own range measurements, and runs one safety
/// filter on its own estimates (Fig. 2.1, §4.4; docs/swarm.md). With two robots it is the thesis's
/// two-robot simulation, bit for bit.
///
/// Per step k (period T_s): estimators are created for the neighbours that came within the sensing range
/// (and dropped for those that left), ranges are measured at the true state, each estimator updates, each
/// robot's nominal controller (own-state feedback, possibly noisy) gives u_ref, its filter gives u_k (one
/// QP with one half-plane per active neighbour), the plants move exactly under the zero-order hold (plus
/// any disturbance), and each estimator predicts with the noisy measured velocities ũ_k of its two robots.
/// Random numbers come from one stream per run in a fixed order (docs/swarm.md, "Random numbers"), drawn
/// before each phase is computed, so that a run's results do not depend on the threads it uses; a
/// campaign runs independent seeded runs in parallel, its results do not depend on the thread count.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "relsafe/sim/consistency.hpp"
#include "relsafe/sim/scenario.hpp"

namespace relsafe {

/// The two-robot view of a step (robots 1 and 2 and their estimates of each other): what the two-robot
/// files (runs/run_NNN.csv, the UWB log) hold. Produced for two-robot scenarios only.
struct StepRecord {
  double t = 0.0;
  std::array<Pose2, 2> pose{};  ///< world poses
  // Eigen vectors are not zeroed by {}: every Eigen member is initialized explicitly (the final step has no input).
  std::array<RelState, 2> rel_true{RelState::Zero(), RelState::Zero()};  ///< x_12^1 and x_21^2
  std::array<RelState, 2> rel_hat{RelState::Zero(), RelState::Zero()};   ///< each robot's estimate
  std::array<double, 2> pos_error{};                                     ///< ‖p − p̂‖ per robot
  std::array<double, 2> nees{};                                          ///< full-state NEES per robot
  std::array<double, 2> trace_Ppp{};                                     ///< tr P_pp per robot
  std::array<double, kMaxRanges> ranges1{};                              ///< robot 1's measured ranges (layout order)
  int num_ranges = 0;
  std::array<Vec2, 2> v_ref{Vec2::Zero(), Vec2::Zero()};
  std::array<Vec2, 2> v{Vec2::Zero(), Vec2::Zero()};
  std::array<double, 2> omega{};             ///< applied yaw rates
  std::array<Twist2, 2> u_meas{};            ///< measured velocities ũ = u + w shared after this step (EKF inputs)
  std::array<double, 2> constraint_value{};  ///< aᵀv − b of each robot's condition at the applied v
  std::array<bool, 2> active{};
  std::array<bool, 2> infeasible{};
  double distance = 0.0;  ///< true centre distance ‖p_12‖
  // Trust (docs/trust.md)
  std::array<bool, 2> wrong_basin{};  ///< estimate nearer the twin of the truth than the truth (in_wrong_basin)
  std::array<double, 2> truth_basin_weight{};  ///< weight of the hypotheses in the truth's basin (1 or 0 for one EKF)
  std::array<int, 2> hypotheses{};             ///< constraints enforced by the filter (1 unless twin_ekf is unresolved)
  /// pᵀv − wα(‖p‖² − 4R²) at the TRUE p and the applied v: > 0 is a true-constraint violation (docs/trust.md).
  std::array<double, 2> true_constraint_value{};
  /// The event C̄₁ of Thm 6's proof: min over the enforced hypotheses of
  /// p̂ᵀv − wα h(p̂) + ‖e‖k_b + wα(‖e‖² + 4R‖e‖) with the actual ‖e‖; > 0 is C̄₁.
  std::array<double, 2> c1_value{};
};

struct EstimationStats {
  double mean = 0.0, rms = 0.0, max = 0.0, p95 = 0.0;  ///< of ‖e‖ = ‖p − p̂‖
  double heading_rms = 0.0;                            ///< of the wrapped heading error
  double nees_mean = 0.0;                              ///< full-state NEES, mean over the run (expected 3)
  /// ‖e‖ over the steps where the true distance is below the filter's activation range: the error
  /// the safety condition actually sees, i.e. the empirical γ for Prop 1 / Prop 2 (0 if never close).
  double near_max = 0.0, near_p95 = 0.0;
};

/// Theorem 6 moment calibration data of a run (docs/trust.md): sums over the robot-steps where the filter
/// was active, with Γ₁ = k_b‖e‖ + wα(‖e‖² + 4R‖e‖) the actual value and the estimator's tr P_pp.
struct MomentSums {
  int n = 0;
  double A = 0.0;  ///< Σ wα tr P_pp
  double B = 0.0;  ///< Σ (k_b + 4Rwα) √tr P_pp
  double C = 0.0;  ///< Σ Γ₁
  MomentSums& operator+=(const MomentSums& o) {
    n += o.n;
    A += o.A;
    B += o.B;
    C += o.C;
    return *this;
  }
};

/// The inflation κ ≥ 1 that makes the believed Σ[k_b m1 + wα(m2 + 4R m1)], with m1 = √(κ tr P), m2 = κ tr P,
/// equal the actual ΣΓ₁ (the root of A s² + B s = C, κ = s²), floored at 1; 1 when there is no data.
double calibrated_moment_inflation(const MomentSums& s);

/// One robot in a step of any swarm (the long per-run file, docs/simulate.md).
struct RobotStep {
  Pose2 pose{};               ///< world pose (of the wheel axis for a unicycle)
  Vec2 v_ref = Vec2::Zero();  ///< nominal body-frame velocity (of the offset point for a unicycle)
  Vec2 v = Vec2::Zero();      ///< filtered body-frame velocity (idem)
  double forward = 0.0;       ///< applied forward speed v (a unicycle; v.x() for a holonomic robot)
  double omega = 0.0;         ///< applied yaw rate
  int neighbours = 0;         ///< neighbours within the sensing range (estimators kept)
  int enforced = 0;           ///< half-planes the filter enforced
  bool active = false;
  bool infeasible = false;
  double constraint_value = 0.0;  ///< largest aᵀv − b over the neighbours' half-planes at the applied v
  double nearest = 0.0;           ///< true centre distance to the nearest other robot
  double max_pos_error = 0.0;     ///< largest ‖p − p̂‖ over its estimates
  double goal_error = 0.0;        ///< distance of the controlled point to its goal
  bool stalled = false;           ///< no progress towards the goal for the deadlock time (a deadlock)
};

/// A step of the swarm: every robot, and the pair closest to each other.
struct SwarmStep {
  double t = 0.0;
  double min_distance = 0.0;  ///< smallest true centre distance over the pairs
  int closest_pair[2] = {0, 1};
  int colliding_pairs = 0;  ///< pairs closer than their collision distance this step
  std::span<const RobotStep> robots;
};

struct RunSummary {
  std::uint64_t seed = 0;
  int steps = 0;
  int robots = 2;
  double min_distance = 0.0;  ///< smallest true centre distance over the pairs and the run
  double min_distance_time = 0.0;
  int collision_steps = 0;  ///< steps with a pair closer than its collision distance (2R for holonomic robots)
  /// Between samples (docs/simulate.md, "Between samples"): the smallest centre distance over every held step
  /// [t, t + T_s] — exact (closed form on the chord) for steps where no robot turned, else a certified lower
  /// bound (the chord's minimum less both arcs' deviation bounds); between_samples_exact says which.
  double min_distance_between_samples = 0.0;
  bool between_samples_exact = true;
  int collision_steps_between_samples =
      0;                      ///< held steps during which a pair may come closer than its collision distance
  int infeasible_steps = 0;   ///< robot-steps where the QP had no admissible solution
  int active_steps = 0;       ///< robot-steps where the filter was active
  bool reached_goal = false;  ///< every robot within goal_tolerance of its goal at the end
  std::vector<double> final_goal_error;
  std::vector<EstimationStats> estimation;  ///< per robot, over its estimates of all its neighbours
  // Swarm (docs/simulate.md, "Swarm metrics")
  std::vector<double> pair_min_distance;  ///< per unordered pair (i < j, pair_index order), over the run
  int collision_pairs = 0;                ///< pairs that came closer than their collision distance at least once
  int robots_at_goal = 0;
  std::vector<double> deadlock_time;  ///< per robot: when its deadlock began (s), −1 when none
  int deadlocked_robots = 0;
  int over_capacity_steps = 0;      ///< robot-steps with more active neighbours than the QP takes (kMaxQpHalfPlanes)
  int moments_below_set_steps = 0;  ///< Thm 6 robot-steps that used moments below the set's (m1, m2) (docs/trust.md)
  // Trust (docs/trust.md)
  std::vector<int> wrong_basin_steps;       ///< steps whose estimate is in the wrong basin, per robot
  std::vector<int> wrong_basin_near_steps;  ///< of those, while the true distance is below the activation range
  double first_wrong_basin_time = -1.0;     ///< s; −1 when never
  int unresolved_steps = 0;                 ///< robot-steps the filter enforced more than one hypothesis (twin_ekf)
  int twin_switches = 0;                    ///< changes of the dominant hypothesis (twin_ekf), both robots
  int twin_reseeds = 0;                     ///< minority restarts (twin_ekf), both robots
  int checked_steps = 0;         ///< robot-steps active with a feasible QP: where the theorem's premise holds
  int true_violation_steps = 0;  ///< of those, true_constraint_value > 0
  int c1_violation_steps = 0;    ///< of those, c1_value > 0 (the event C̄₁)
  MomentSums moments{};          ///< over the active robot-steps
};

struct RunResult {
  RunSummary summary;
  std::array<RelState, 2> initial_estimate{};  ///< each EKF's prior x̂_{0/−1}
  std::vector<StepRecord> steps;               ///< empty unless recorded (simulate_run with record = true)
};

/// Index of the unordered pair (i, j), i ≠ j, among the N(N − 1)/2 pairs ordered (0,1), (0,2), ..., (1,2), ...
inline std::size_t pair_index(int i, int j, int n) {
  if (i > j) std::swap(i, j);
  return static_cast<std::size_t>(i) * static_cast<std::size_t>(2 * n - i - 1) / 2 +
         static_cast<std::size_t>(j - i - 1);
}

/// Receives a run's steps as simulate_run produces them, so that nothing has to be kept: the memory
/// of a run does not grow with its steps (docs/simulate.md, "Memory").
class StepSink {
 public:
  virtual ~StepSink() = default;
  /// Once, before the first step (two robots): each EKF's prior x̂_{0/−1}.
  virtual void begin(const std::array<RelState, 2>& initial_estimate) { (void)initial_estimate; }
  /// Steps k = 0..steps in order, each complete (with the input applied over [t_k, t_{k+1}));
  /// `final` marks the last, the final state, which has no input. Two-robot scenarios only.
  virtual void step(const StepRecord& rec, bool final) { (void)rec, (void) final; }
  /// The same steps for any N, every robot (called before step() for two robots).
  virtual void swarm_step(const SwarmStep& st, bool final) { (void)st, (void) final; }
  /// False: swarm_step() is never called, and what only it carries (RobotStep::nearest, an O(N²) scan
  /// of every pair) is not computed. Nothing else of the run changes.
  virtual bool wants_swarm_steps() const { return true; }
};

/// One closed-loop run with its own seed; each step goes to `sink` (may be null) as it is produced.
/// `threads` > 1 shares each step's robots among that many threads; the results are the same bits.
RunResult simulate_run(const Scenario& sc, std::uint64_t seed, StepSink* sink, int threads = 1);
/// The same, keeping every step in RunResult::steps when `record` (memory grows with the steps).
RunResult simulate_run(const Scenario& sc, std::uint64_t seed, bool record = true);

struct CampaignOptions {
  int runs = 1;
  std::uint64_t seed = 1;  ///< run k uses run_seed(seed, k)
  int threads = 0;         ///< 0: hardware concurrency
  /// Finished runs wait for their predecessors in a buffer of this many runs, so that they are
  /// folded into the totals in run order (0: 4 × threads). A worker does not start run k before
  /// run k − window is folded.
  int reorder_window = 0;
  /// Called by the worker before run k (k = 0..runs−1, any order, concurrently): the sink that receives
  /// run k's steps, or null. Unset: no sink.
  std::function<std::unique_ptr<StepSink>(int run)> step_sink;
  /// Called for each run in run order, serialized, once it is folded into the totals.
  std::function<void(int run, const RunResult& result)> on_run;
  std::function<void(int done, int total)> progress;  ///< called (serialized) after each run
};

struct CampaignSummary {
  int runs = 0;
  int runs_with_collision = 0;
  int collision_steps = 0;
  int runs_with_infeasible = 0;
  int infeasible_steps = 0;
  int runs_reached_goal = 0;
  double min_distance = 0.0;  ///< smallest over runs
  double mean_min_distance = 0.0;
  double min_distance_between_samples = 0.0;  ///< smallest over runs (RunSummary's field)
  int collision_steps_between_samples = 0;    ///< summed over runs
  double max_pos_error = 0.0;                 ///< largest ‖e‖ seen by either robot over whole runs
  double max_near_pos_error = 0.0;            ///< largest ‖e‖ while within the activation range: the empirical γ
  // Swarm (docs/simulate.md, "Swarm metrics")
  int robots = 2;
  int collision_pairs = 0;  ///< summed over runs
  int robots_at_goal = 0;   ///< robot-runs
  int runs_with_deadlock = 0;
  int deadlocked_robots = 0;  ///< robot-runs
  int over_capacity_steps = 0;
  int moments_below_set_steps = 0;
  double mean_p95_pos_error = 0.0;
  double mean_nees = 0.0;
  // Trust (docs/trust.md)
  int runs_with_wrong_basin = 0;
  int wrong_basin_steps = 0;       ///< robot-steps
  int wrong_basin_near_steps = 0;  ///< robot-steps while closer than the activation range
  int unresolved_steps = 0;
  int twin_switches = 0;
  int twin_reseeds = 0;
  int checked_steps = 0;
  int true_violation_steps = 0;
  int c1_violation_steps = 0;
  double nominal_violation_rate = 0.0;  ///< η/2 (Thm 6's bound on P(C̄₁) per robot)
  MomentSums moments{};
  NeesConsistency nees{};  ///< per-step ANEES over runs and robots with its χ² band
};

/// A campaign's results: totals and the per-step ANEES, nothing per run (CampaignOptions::on_run
/// sees each run). Its memory is O(steps + window × steps) whatever the number of runs.
struct CampaignResult {
  CampaignSummary totals;
  std::vector<double> anees;  ///< per step: mean NEES over runs and both robots
};

/// Runs the campaign on `threads` workers; totals are folded in run order, so they are the same bits
/// for every thread count and window.
CampaignResult run_campaign(const Scenario& sc, const CampaignOptions& opt);

/// The calibration workflow of Theorem 6's moments (`relsafe consistency --calibrate`, docs/trust.md): the
/// evaluation campaign as given; then, with a calibration, a separate campaign on its own seed chooses
/// κ = calibrated_moment_inflation of its moment sums, and the evaluation campaign runs again with
/// filter.moment_inflation = κ (same seed, so the two evaluations differ only by κ).
struct CalibrationCampaign {
  int runs = 1;
  std::uint64_t seed = 2;  ///< must differ from the evaluation seed (std::invalid_argument otherwise)
};
struct CalibratedCampaign {
  CampaignResult before;  ///< the evaluation campaign with the scenario's own moment_inflation
  bool calibrated = false;
  CalibrationCampaign calibration{};
  MomentSums calibration_sums{};
  double kappa = 1.0;    ///< the chosen moment_inflation
  CampaignResult after;  ///< the evaluation campaign with moment_inflation = κ (when calibrated)
};
enum class CampaignStage { evaluation, calibration, calibrated_evaluation };
/// `progress(stage, done, total)` is called as CampaignOptions::progress of each stage's campaign.
CalibratedCampaign run_calibrated_campaign(const Scenario& sc, const CampaignOptions& evaluation,
                                           const std::optional<CalibrationCampaign>& calibration,
                                           const std::function<void(CampaignStage, int, int)>& progress = {});

/// Condition constants of robot i at time t (Thm 5's M(t), Ṁ(t) follow filter.iss_decay).
ConditionParams<double> condition_params_at(const Scenario& sc, int robot, double t);

}  // namespace relsafe
