#pragma once
/// @file replay.hpp
/// Runs a relative EKF (or the twin-aware bank) over a recorded UWB log (irregular time steps, missing
/// ranges, per-row range std's), in robot 1's view or robot 2's, optionally with a range bias (constant
/// or affine in distance per pair) and the range noise (common-mode and per-pair variances) calibrated
/// on a ground-truth window, innovation gating with lock-out detection and recovery, a burn-in window,
/// and evaluates every condition family open loop on the estimates (docs/replay.md).
///
/// Order per row k (as in the simulator): predict from row k−1 with the velocities of row k−1 held
/// over dt = t_k − t_{k−1} (4.29), then gate and update with the ranges of row k. So a log written by
/// `relsafe simulate --log` replays to the simulator's own estimates.
#include <algorithm>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "relsafe/core/conditions.hpp"
#include "relsafe/core/ekf.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/core/twin_ekf.hpp"
#include "relsafe/core/unicycle.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/uwb_log.hpp"

namespace relsafe {

/// A bias model fitted on ground truth: the residual r = d̃ − d(x_true) of each pair by least squares as
/// a constant c_k or as c_k + s_k·d (RangeBias: d̃ = c + (1 + s)·d).
enum class BiasCalibration { none, constant, affine };
const char* bias_calibration_name(BiasCalibration b);

/// After a lock-out is detected: nothing (warn only), or a recovery with the gate opened for one
/// lock-out window: a re-initialisation from the row's ranges (a least-squares fix of the relative pose
/// from the ranges alone, covariance back to the prior's) when the row has at least 6 ranges (twice the
/// states) and the fix explains them more than three times better (RMS residual, at least the
/// configured σ) than the estimate — it ran away — and
/// otherwise an inflation of the covariance by the prior's (the gate was too tight for the noise).
enum class LockoutRecovery { none, reinit };

struct ReplayOptions {
  EstimatorKind estimator = EstimatorKind::ekf;  ///< ekf or twin_ekf
  TwinEkfConfig twin{};
  EkfConfig ekf{};  ///< robot 1's view (view 2 runs ekf.swapped(robot 1's layout))
  Mat3 P0 = 0.1 * Mat3::Identity();
  std::optional<RelState> init;  ///< robot 1's prior estimate; else the log's `# init:`, else the first ground truth
  int view = 1;                  ///< 1: robot 1's estimate of robot 2; 2: robot 2's of robot 1 (the same log)
  bool use_range_std = true;     ///< the log's std_n_m columns as per-row variances (ekf only)
  double burn_in = 0.0;          ///< s from the first row: rows before it are filtered but not in the statistics
  double gate_sigma = 0.0;       ///< reject ranges with |innovation| > gate_sigma·√S_kk; 0 = no gating
  /// Lock-out: the gate rejected more than lockout_fraction of the measured ranges over the last
  /// lockout_window rows (checked once the window is full, and again a window after a recovery).
  double lockout_fraction = 0.3;
  int lockout_window = 20;
  LockoutRecovery lockout_recovery = LockoutRecovery::reinit;
  BiasCalibration calibrate_bias = BiasCalibration::none;
  bool calibrate_noise = false;  ///< σ_c² and σ_k² from the calibration window (needs a bias model)
  double calib_t0 = -INFINITY, calib_t1 = INFINITY;  ///< calibration window (s), both ends included
  std::vector<Family> families{Family::cor1, Family::prop1, Family::prop2, Family::thm5, Family::thm6};
  double activation_range = 2.0;
  /// l > 0: both robots are unicycles (differential drive) steering the point l ahead of the wheel axis
  /// (unicycle.hpp), as the simulator's `model: {kind: unicycle, offset: l}`: the open-loop analysis
  /// filters the offset points in the unicycle box of the set's limits and maps the result to (v, ω).
  /// 0: holonomic robots.
  double unicycle_offset = 0.0;
};

struct ReplayFamilyStep {
  Vec2 v = Vec2::Zero();          ///< filtered input (from vref), or the logged velocity without vref
  double constraint_value = 0.0;  ///< aᵀv − b at the estimate
  bool active = false, infeasible = false;
  bool true_violation = false;  ///< active and v breaks (4.5) at the true state: pᵀv > w α h(p)
  /// Unicycles (unicycle_offset > 0): the (v, ω) that realise v (body_si_to_uni); v and the half-planes
  /// are then those of the offset points, and true_violation is (4.5) at the true offset points.
  UnicycleInput unicycle{};
};

/// The most families one replay evaluates (ReplayOptions::families; the five decentralized ones, a
/// family listed more than once counting each time).
inline constexpr std::size_t kMaxReplayFamilies = 8;

/// One row's ReplayFamilyStep per family, in ReplayOptions::families order, in fixed storage: a kept step
/// costs no heap allocation.
class ReplayFamilySteps {
 public:
  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  /// Precondition: n ≤ kMaxReplayFamilies (replay_log checks the options).
  void resize(std::size_t n) { n_ = std::min(n, kMaxReplayFamilies); }
  ReplayFamilyStep& operator[](std::size_t f) { return steps_[f]; }
  const ReplayFamilyStep& operator[](std::size_t f) const { return steps_[f]; }
  const ReplayFamilyStep* begin() const { return steps_.data(); }
  const ReplayFamilyStep* end() const { return steps_.data() + n_; }

 private:
  std::array<ReplayFamilyStep, kMaxReplayFamilies> steps_{};
  std::size_t n_ = 0;
};

/// A replayed row's values other than its per-pair and per-family ones (fixed size).
struct ReplayStepFields {
  double t = 0.0;
  RelState x_hat;
  Mat3 P;
  std::optional<RelState> truth;
  double pos_error = NAN, heading_error = NAN, nees = NAN;
  bool in_statistics = false;  ///< after the burn-in, with ground truth
  bool wrong_basin = false;    ///< the estimate is nearer the truth's mirror twin than the truth
  bool recovered = false;      ///< a lock-out was detected and recovered from at this row
};

/// One replayed row as a ReplayStepSink receives it (room for kMaxRanges pairs and kMaxReplayFamilies families).
struct ReplayStep : ReplayStepFields {
  RangeVector innovation;  ///< d̃ − d̂(x̂⁻) per pair, d̂ with the bias model (NaN when missing)
  RangeMask rejected;      ///< gated out
  ReplayFamilySteps family;
};

/// The kept rows of a replay: each row's fixed fields, and its innovations, gate flags and family steps in flat
/// arrays of the replay's pairs and families per row (not kMaxRanges and kMaxReplayFamilies).
class ReplaySteps {
 public:
  std::size_t size() const { return fields_.size(); }
  bool empty() const { return fields_.empty(); }
  void reserve(std::size_t n);
  /// Appends a copy of `step`. Every step has the first one's numbers of pairs and families (std::invalid_argument
  /// otherwise).
  void push_back(const ReplayStep& step);
  /// Step i into `step` (no allocation). Precondition: i < size().
  void get(std::size_t i, ReplayStep& step) const;
  ReplayStep operator[](std::size_t i) const {
    ReplayStep step;
    get(i, step);
    return step;
  }
  ReplayStep front() const { return (*this)[0]; }
  ReplayStep back() const { return (*this)[size() - 1]; }
  const ReplayStepFields& fields(std::size_t i) const { return fields_[i]; }

  /// Iterates the steps by value (each a copy, as operator[]).
  class const_iterator {
   public:
    const_iterator(const ReplaySteps* s, std::size_t i) : s_(s), i_(i) {}
    ReplayStep operator*() const { return (*s_)[i_]; }
    const_iterator& operator++() {
      ++i_;
      return *this;
    }
    bool operator==(const const_iterator& o) const { return i_ == o.i_; }
    bool operator!=(const const_iterator& o) const { return i_ != o.i_; }

   private:
    const ReplaySteps* s_;
    std::size_t i_;
  };
  const_iterator begin() const { return {this, 0}; }
  const_iterator end() const { return {this, size()}; }

 private:
  int num_ranges_ = 0;
  std::size_t num_families_ = 0;
  std::vector<ReplayStepFields> fields_;
  std::vector<double> innovation_;        ///< step i's pairs at [i·num_ranges_, (i + 1)·num_ranges_)
  std::vector<unsigned char> rejected_;   ///< likewise
  std::vector<ReplayFamilyStep> family_;  ///< step i's families at [i·num_families_, (i + 1)·num_families_)
};

/// Residual d̃ − d(x_true) of one pair over a set of rows, without and with the bias model.
struct ResidualStats {
  int samples = 0;
  double mean_before = NAN, rms_before = NAN, mean_after = NAN, rms_after = NAN;
};

struct PairReport {
  std::string name;  ///< range_n_m in this view's tag numbering
  int measured = 0, used = 0, rejected = 0;
  int negative = 0;         ///< measured ranges below 0 m (used as measured: the noise model allows them)
  double bias = 0.0;        ///< calibrated offset c_k (0 without calibration)
  double bias_slope = 0.0;  ///< calibrated slope s_k (affine)
  int bias_samples = 0;
  double noise_variance = NAN;  ///< calibrated σ_k² (calibrate_noise)
  double innovation_mean = 0.0, innovation_rms = 0.0;
  std::optional<double> truth_residual_mean, truth_residual_std;  ///< of d̃ − d(x_true), all rows
  ResidualStats in_sample, out_of_sample;                         ///< inside / outside the calibration window
};

struct FamilyReport {
  Family family;
  int active_steps = 0, infeasible_steps = 0, true_violation_steps = 0;
  double max_constraint_value = -INFINITY;  ///< largest aᵀv − b at the estimate while active
  /// Unicycles: rows where the filter is active and |ω| reaches the turn-rate limit ω_max (the correction
  /// needs at least ω_max), rows where it reverses the robot (v < 0 for a reference with forward speed
  /// > 0), and the largest |ω| and |v| over the rows after the burn-in.
  int turn_limited_steps = 0, reversal_steps = 0;
  double max_abs_omega = 0.0, max_abs_forward = 0.0;
};

/// The estimate's accuracy over a set of rows (with ground truth, after the burn-in).
struct AccuracyReport {
  int rows = 0;
  double position_rmse = NAN, heading_rmse = NAN, nees_mean = NAN, nees_band_lo = NAN, nees_band_hi = NAN;
};

struct LockoutEvent {
  double t = 0.0;
  double rejected_fraction = 0.0;                ///< over the window that tripped the detector
  double error_before = NAN, error_after = NAN;  ///< ‖e‖ before and after the recovery (with ground truth)
  bool reinitialised = false;                    ///< the recovery re-initialised from the ranges (else: inflated P)
};

struct ReplayReport {
  int view = 1;
  int rows = 0;
  double duration = 0.0;
  bool has_truth = false;
  int truth_rows = 0;    ///< rows with ground truth after the burn-in (the statistics' rows)
  int burn_in_rows = 0;  ///< rows before the burn-in ended
  double position_rmse = NAN, heading_rmse = NAN;
  double nees_mean = NAN, nees_band_lo = NAN, nees_band_hi = NAN;  ///< 95% band of the mean (anees_band)
  /// Of ‖e‖ (the empirical γ): max, and the quantiles of statistics.hpp — exact up to
  /// QuantileSketch::kExactCapacity rows with ground truth, beyond that at most 0.39 % above.
  double error_max = NAN, error_p50 = NAN, error_p95 = NAN, error_p99 = NAN;
  double error_mean = NAN, error_mean_square = NAN;  ///< E‖e‖, E‖e‖² over the statistics' rows
  bool error_quantiles_exact = true;
  /// ‖e‖ of the statistics' rows in time order, every error_sample_stride-th (the stride doubles so that
  /// at most kMaxErrorSample are kept): for order-statistic bounds that thin correlated rows.
  std::vector<double> error_sample;
  long long error_sample_stride = 1;
  static constexpr std::size_t kMaxErrorSample = 8192;
  bool calibrated = false;
  int calibration_rows = 0;                 ///< rows with ground truth in the calibration window
  double common_mode_variance = NAN;        ///< calibrated σ_c² (calibrate_noise)
  AccuracyReport in_sample, out_of_sample;  ///< the statistics' rows inside / outside the calibration window
  /// At the row of the smallest true distance ‖p‖: the estimate's ‖p̂‖ there; and the smallest ‖p̂‖.
  double closest_t = NAN, closest_true = NAN, closest_estimated = NAN, min_estimated = NAN;
  int wrong_basin_steps = 0;  ///< statistics' rows in the wrong basin (in_wrong_basin)
  bool layout_has_twin = false;
  int rejected = 0;
  std::vector<LockoutEvent> lockouts;
  std::vector<PairReport> pairs;
  std::vector<FamilyReport> families;
  /// Unicycles (unicycle_offset > 0): the offset l, the turn-rate limit ω_max of the set's limits, and
  /// the check that the log's robot (this view's) drives like one: RMS of its logged lateral and forward
  /// velocities over the rows after the burn-in (a unicycle's lateral velocity is 0).
  double unicycle_offset = 0.0, turn_rate_limit = NAN;
  double lateral_speed_rms = NAN, forward_speed_rms = NAN;
  /// The lateral RMS exceeds kMaxLateralShare of the forward RMS: not a unicycle, or a wrong frame. (Odometry
  /// from poses a window apart has a lateral part even for a unicycle: the chord of an arc turned by ωΔt
  /// leaves the heading by ωΔt/2, tan(0.7 rad/2) ≈ 0.36 at 80°/s and 1 Hz at the peaks.)
  bool lateral_velocity_suspect = false;
  static constexpr double kMaxLateralShare = 0.3;
};

struct ReplayResult {
  ReplayReport report;
  ReplaySteps steps;
};

/// Estimator settings chosen by the caller (unset: the log's header, else the default).
struct ReplayEstimatorChoice {
  std::optional<double> Q, V, P0, beta;  ///< Q·I6, V·I, P0·I3, β
  std::string ekf;                       ///< `key=value …` entries as in the log's `# ekf:` line (docs/replay.md)
};
/// Sets ro.ekf and ro.P0: each setting from `choice`, else the log's `# ekf:` line over the thesis's form,
/// else (a log without that line) the recommended continuous-time estimator. Returns where they came from.
std::string set_replay_estimator(ReplayOptions& ro, const UwbLogHeader& header, int num_ranges,
                                 const ReplayEstimatorChoice& choice);
/// The unicycle offset of a replay (ReplayOptions::unicycle_offset): `option` when given (it must be a number
/// > 0: InputError naming `option_name`), else the log's `# unicycle:` line, else 0 (holonomic robots).
/// replay_log checks l < R against the parameter set.
double replay_unicycle_offset(const std::optional<double>& option, const UwbLogHeader& header,
                              const std::string& option_name);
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

/// Replays a log row by row as `log` reads it (once more per calibration pass); each row's result goes to
/// `sink` (may be null). The memory does not grow with the rows (docs/replay.md).
/// Throws InputError when no prior estimate can be found (no option, no header, no ground truth), when
/// the calibration window holds no row of the log or no ground truth of a pair.
ReplayReport replay_log(UwbLogReader& log, const ParameterSet& ps, const ReplayOptions& opt, ReplayStepSink* sink);

/// The same over a log in memory, keeping every row's result.
ReplayResult replay_log(const UwbLog& log, const ParameterSet& ps, const ReplayOptions& opt);

/// A least-squares fix of the relative state from one row's ranges alone (Gauss–Newton on (3.6)–(3.7)
/// from starting poses around the ring of radius mean(d̃), several headings; the smallest residual
/// wins; among fits as good, the one nearest `near` when given, which is also a start), `bias` the range
/// model's. nullopt with fewer than 3 ranges. With collinear tags the fix is one of the pose and its
/// mirror twin (the one nearest `near`).
std::optional<RelState> relative_state_from_ranges(const RangeVector& d, const RangeMask& valid,
                                                   const TagLayout& layout, const RangeBias& bias,
                                                   const RelState* near = nullptr);

}  // namespace relsafe
