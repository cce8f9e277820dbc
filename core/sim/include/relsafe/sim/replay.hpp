#pragma once
/// @file replay.hpp
/// Runs robot 1's relative EKF over a recorded UWB log (irregular time steps, missing ranges),
/// optionally with a constant per-pair range bias calibrated on ground truth and innovation gating,
/// and evaluates every condition family open loop on the estimates.
///
/// Order per row k (as in the simulator): predict from row k−1 with the velocities of row k−1 held
/// over dt = t_k − t_{k−1} (4.29), then gate and update with the ranges of row k. So a log written by
/// `relsafe simulate --log` replays to the simulator's own estimates.
#include <optional>
#include <string>
#include <vector>

#include "relsafe/core/conditions.hpp"
#include "relsafe/core/ekf.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/sim/uwb_log.hpp"

namespace relsafe {

struct ReplayOptions {
  EkfConfig ekf{};
  Mat3 P0 = 0.1 * Mat3::Identity();
  std::optional<RelState> init;    ///< prior estimate; else the log's `# init:`, else its first ground truth
  double gate_sigma = 0.0;         ///< reject ranges with |innovation| > gate_sigma·√S_kk; 0 = no gating
  bool calibrate_bias = false;     ///< estimate a constant bias per pair from rows with ground truth
  double calib_t0 = -INFINITY, calib_t1 = INFINITY;  ///< calibration window (s)
  std::vector<Family> families{Family::cor1, Family::prop1, Family::prop2, Family::thm5, Family::thm6};
  double activation_range = 2.0;
};

struct ReplayFamilyStep {
  Vec2 v = Vec2::Zero();           ///< filtered input (from vref1), or the logged v1 without vref
  double constraint_value = 0.0;   ///< aᵀv − b at the estimate
  bool active = false, infeasible = false;
  bool true_violation = false;     ///< active and v breaks (4.5) at the true state: pᵀv > w α h(p)
};

struct ReplayStep {
  double t = 0.0;
  RelState x_hat;
  Mat3 P;
  std::optional<RelState> truth;
  double pos_error = NAN, heading_error = NAN, nees = NAN;
  RangeVector innovation;  ///< d̃ − b̂ − d(x̂⁻) per pair (NaN when missing)
  RangeMask rejected;      ///< gated out
  std::vector<ReplayFamilyStep> family;
};

struct PairReport {
  std::string name;      ///< range_n_m
  int measured = 0, used = 0, rejected = 0;
  double bias = 0.0;     ///< calibrated bias (0 without calibration)
  int bias_samples = 0;
  double innovation_mean = 0.0, innovation_rms = 0.0;
  std::optional<double> truth_residual_mean, truth_residual_std;  ///< of d̃ − d(x_true)
};

struct FamilyReport {
  Family family;
  int active_steps = 0, infeasible_steps = 0, true_violation_steps = 0;
  double max_constraint_value = -INFINITY;  ///< largest aᵀv − b at the estimate while active
};

struct ReplayReport {
  int rows = 0;
  double duration = 0.0;
  bool has_truth = false;
  int truth_rows = 0;
  double position_rmse = NAN, heading_rmse = NAN;
  double nees_mean = NAN, nees_band_lo = NAN, nees_band_hi = NAN;  ///< 95% band of the mean (anees_band)
  /// Of ‖e‖ (the empirical γ): max, and the quantiles of statistics.hpp — exact up to
  /// QuantileSketch::kExactCapacity rows with ground truth, beyond that at most 0.39 % above.
  double error_max = NAN, error_p50 = NAN, error_p95 = NAN, error_p99 = NAN;
  bool error_quantiles_exact = true;
  int rejected = 0;
  std::vector<PairReport> pairs;
  std::vector<FamilyReport> families;
};

struct ReplayResult {
  ReplayReport report;
  std::vector<ReplayStep> steps;
};

/// Estimator settings chosen by the caller (unset: the log's header, else the thesis default).
struct ReplayEstimatorChoice {
  std::optional<double> Q, V, P0, beta;  ///< Q·I6, V·I, P0·I3, β
};
/// Sets ro.ekf.Q, ro.ekf.range_variance, ro.ekf.beta and ro.P0: each from `choice`, else the log's header
/// (validated when read), else the thesis's 0.0025, 0.01, 0 and 0.1.
void set_replay_estimator(ReplayOptions& ro, const UwbLogHeader& header, const ReplayEstimatorChoice& choice);
/// The parameter-set file of a replay: `params` when not empty, else the log's `# params:` line (relative to
/// the log's directory). Throws InputError (naming `option`) when neither is there.
std::string replay_parameter_file(const std::string& log_path, const std::string& params, const std::string& option);

/// Receives each replayed row as it is computed (the streamed replay keeps no rows).
class ReplayStepSink {
 public:
  virtual ~ReplayStepSink() = default;
  /// Once, before the first row: the report's pair names, calibrated biases and families.
  virtual void begin(const ReplayReport& report) { (void)report; }
  virtual void step(const ReplayStep& step) = 0;
};

/// Replays a log row by row as `log` reads it (twice when calibrating the bias); each row's result
/// goes to `sink` (may be null). The memory does not grow with the rows (docs/replay.md).
/// Throws InputError when no prior estimate can be found (no option, no header, no ground truth).
ReplayReport replay_log(UwbLogReader& log, const ParameterSet& ps, const ReplayOptions& opt, ReplayStepSink* sink);

/// The same over a log in memory, keeping every row's result.
ReplayResult replay_log(const UwbLog& log, const ParameterSet& ps, const ReplayOptions& opt);

}  // namespace relsafe
