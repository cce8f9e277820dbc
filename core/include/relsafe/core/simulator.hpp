#pragma once
/// @file simulator.hpp
/// Closed-loop simulation of the two robots, decentralized as in the thesis: each robot runs its own
/// EKF on its own range measurements and its own safety filter on its own estimate (Fig. 2.1, §4.4).
///
/// Per step k (period T_s): ranges are measured at the true state, each EKF updates, each robot's
/// nominal controller (own-state feedback, possibly noisy) gives u_ref, its filter gives u_k, the
/// plants move exactly under the zero-order hold (plus any disturbance), and each EKF predicts with
/// the noisy measured velocities ũ_k of both robots. A campaign runs independent seeded runs in
/// parallel; its results do not depend on the thread count.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "relsafe/core/scenario.hpp"

namespace relsafe {

struct StepRecord {
  double t = 0.0;
  std::array<Pose2, 2> pose{};         ///< world poses
  std::array<RelState, 2> rel_true{};  ///< x_12^1 and x_21^2
  std::array<RelState, 2> rel_hat{};   ///< each robot's estimate
  std::array<double, 2> pos_error{};   ///< ‖p − p̂‖ per robot
  std::array<double, 2> nees{};        ///< full-state NEES per robot
  std::array<double, 2> trace_Ppp{};   ///< tr P_pp per robot
  std::array<double, kMaxRanges> ranges1{};  ///< robot 1's measured ranges (layout order)
  int num_ranges = 0;
  std::array<Vec2, 2> v_ref{};
  std::array<Vec2, 2> v{};
  std::array<double, 2> omega{};      ///< applied yaw rates
  std::array<Twist2, 2> u_meas{};     ///< measured velocities ũ = u + w shared after this step (EKF inputs)
  std::array<double, 2> constraint_value{};  ///< aᵀv − b of each robot's condition at the applied v
  std::array<bool, 2> active{};
  std::array<bool, 2> infeasible{};
  double distance = 0.0;  ///< true centre distance ‖p_12‖
};

struct EstimationStats {
  double mean = 0.0, rms = 0.0, max = 0.0, p95 = 0.0;  ///< of ‖e‖ = ‖p − p̂‖
  double heading_rms = 0.0;                          ///< of the wrapped heading error
  double nees_mean = 0.0;                            ///< full-state NEES, mean over the run (expected 3)
  /// ‖e‖ over the steps where the true distance is below the filter's activation range: the error
  /// the safety condition actually sees, i.e. the empirical γ for Prop 1 / Prop 2 (0 if never close).
  double near_max = 0.0, near_p95 = 0.0;
};

struct RunSummary {
  std::uint64_t seed = 0;
  int steps = 0;
  double min_distance = 0.0;
  double min_distance_time = 0.0;
  int collision_steps = 0;   ///< steps with ‖p‖ < 2R
  int infeasible_steps = 0;  ///< robot-steps where the QP had no admissible solution
  int active_steps = 0;      ///< robot-steps where the filter was active
  bool reached_goal = false;
  std::array<double, 2> final_goal_error{};
  std::array<EstimationStats, 2> estimation{};
};

struct RunResult {
  RunSummary summary;
  std::array<RelState, 2> initial_estimate{};  ///< each EKF's prior x̂_{0/−1}
  std::vector<StepRecord> steps;  ///< empty unless recorded
};

/// One closed-loop run with its own seed. `record` keeps the per-step time series.
RunResult simulate_run(const Scenario& sc, std::uint64_t seed, bool record = true);

struct CampaignOptions {
  int runs = 1;
  std::uint64_t seed = 1;  ///< run k uses run_seed(seed, k)
  int threads = 0;         ///< 0: hardware concurrency
  bool record_steps = true;
  std::function<void(int done, int total)> progress;  ///< called (serialized) after each run
};

struct CampaignSummary {
  int runs = 0;
  int runs_with_collision = 0;
  int collision_steps = 0;
  int runs_with_infeasible = 0;
  int infeasible_steps = 0;
  int runs_reached_goal = 0;
  double min_distance = 0.0;       ///< smallest over runs
  double mean_min_distance = 0.0;
  double max_pos_error = 0.0;      ///< largest ‖e‖ seen by either robot over whole runs
  double max_near_pos_error = 0.0; ///< largest ‖e‖ while within the activation range: the empirical γ
  double mean_p95_pos_error = 0.0;
  double mean_nees = 0.0;
};

struct CampaignResult {
  std::vector<RunResult> runs;  ///< in run order
  CampaignSummary totals;
};

CampaignResult run_campaign(const Scenario& sc, const CampaignOptions& opt);

/// Condition constants of robot i at time t (Thm 5's M(t), Ṁ(t) follow filter.iss_decay).
ConditionParams<double> condition_params_at(const Scenario& sc, int robot, double t);

}  // namespace relsafe
