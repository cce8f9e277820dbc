#pragma once
/// @file observability_gramian.hpp
/// Observability along a trajectory: the discrete observability Gramian of the linearized relative
/// system over a sliding window of N steps, with the inputs known,
///
///   W = Σ_{j=0}^{N−1} Φ_jᵀ H_jᵀ V⁻¹ H_j Φ_j,   Φ_0 = I,   Φ_{j+1} = A_j Φ_j,
///
/// A_j = discrete_transition_jacobian (4.26) at (x_j, u_self_j, u_other_j), H_j = relative_range_jacobian
/// (4.28) at x_j, V = σ² I. W is the Fisher information about the state at the window start carried
/// by the window's ranges through the known motion (process noise and prior ignored): a snapshot
/// (N = 1) lacks what the motion restores, e.g. the heading or the lateral offset at collinear poses.
#include <array>
#include <limits>
#include <span>
#include <vector>

#include "relsafe/core/range_model.hpp"
#include "relsafe/core/relative_dynamics.hpp"
#include "relsafe/verify/observability.hpp"

namespace relsafe {
struct Scenario;
struct StepRecord;
}  // namespace relsafe

namespace relsafe::verify {

/// One step of a trajectory: the true relative state x_12^1 at t_k = t0 + k T_s and the body twists of
/// the estimating robot (`self`) and of the other robot applied over [t_k, t_k + T_s).
struct TrajectoryStep {
  RelState x = RelState::Zero();
  Twist2 u_self{};
  Twist2 u_other{};
};

/// W over the steps of `window` (all of them, in order). The inputs of the last step are not used.
Mat3 observability_gramian(std::span<const TrajectoryStep> window, const TagLayout& layout, double range_variance,
                           double Ts);

/// The Gramian of the window ending at step k, and the snapshot information at step k for comparison.
struct GramianSample {
  int k = 0;                     ///< window end (the window is k − N + 1 .. k)
  double t = 0.0;                ///< t_k
  InformationSpectrum gramian;   ///< spectrum of W
  InformationSpectrum snapshot;  ///< spectrum of H_kᵀ V⁻¹ H_k
  int gramian_rank = 0;
  int snapshot_rank = 0;
  double min_distance = 0.0;  ///< smallest ‖p‖ over the window's steps
};

struct GramianOptions {
  int window = 20;   ///< N steps (≥ 1)
  double Ts = 0.25;  ///< s
  double t0 = 0.0;   ///< time of step 0
  double rank_tolerance = kDefaultRankTolerance;
};

/// One sample per step k ≥ N − 1 (steps before the first full window have none).
std::vector<GramianSample> sliding_observability_gramian(std::span<const TrajectoryStep> trajectory,
                                                         const TagLayout& layout, double range_variance,
                                                         const GramianOptions& opt);

/// A maximal run of consecutive samples whose λ_min(W) is below the threshold.
struct PoorWindow {
  int k_first = 0, k_last = 0;  ///< window ends of the first and last poor sample
  double t_from = 0.0;          ///< start of the first poor window: t_{k_first − N + 1}
  double t_to = 0.0;            ///< end of the last poor window: t_{k_last}
  int samples = 0;
  double min_lambda = 0.0;    ///< smallest λ_min(W) in the run
  double t_min = 0.0;         ///< window end where it is attained
  double min_distance = 0.0;  ///< smallest ‖p‖ over the run's windows
};

/// Runs of samples with λ_min(W) < threshold (a window is "poor").
std::vector<PoorWindow> poor_windows(const std::vector<GramianSample>& samples, double threshold,
                                     const GramianOptions& opt);

/// What one robot's sliding Gramians along a run say about its estimator (summary.json of `simulate --gramian`).
struct GramianRunSummary {
  double threshold = 0.0;     ///< a window is poor when λ_min(W) < threshold
  std::size_t windows = 0;    ///< samples
  int poor_windows = 0;       ///< poor samples
  int poor_windows_near = 0;  ///< poor samples whose window came closer than `near_range`
  double min_lambda_min = std::numeric_limits<double>::infinity();  ///< smallest λ_min(W); +∞ without samples
  int snapshot_rank_deficient_steps = 0;  ///< samples whose snapshot information H_kᵀV⁻¹H_k has rank < 3
  int restored_by_motion_steps = 0;       ///< of those, the samples whose window Gramian has rank 3
  std::vector<PoorWindow> poor;           ///< poor_windows(samples, threshold, opt)
};
GramianRunSummary summarize_gramian_run(const std::vector<GramianSample>& samples, double threshold, double near_range,
                                        const GramianOptions& opt);

/// The sliding Gramians of both robots' own estimators along a simulated two-robot run: robot i's relative
/// state x_ij^i and the twists it and the other robot applied, with the scenario's range variance, layouts
/// and T_s (opt.Ts and opt.t0 are taken from the scenario and the run; opt.window is kept). Empty for a
/// window < 1 or no steps.
std::array<std::vector<GramianSample>, 2> simulated_run_gramians(const Scenario& sc, std::span<const StepRecord> steps,
                                                                 GramianOptions opt);

/// Default poor-window threshold 1/γ²: below it the window's ranges alone cannot pin the state to a
/// standard deviation of γ in its least-informed direction (Cramér–Rao, prior ignored), γ being the
/// estimation-error bound the parameter set gives the safety conditions (Prop 1, Prop 2).
inline double default_poor_threshold(double gamma) { return 1.0 / (gamma * gamma); }

}  // namespace relsafe::verify
