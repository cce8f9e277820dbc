#pragma once
/// @file estimator_options.hpp
/// The estimator options of ekf.hpp as files and the command line write them, once: their names, their
/// ranges and the one place where a partial setting is applied to an EkfConfig. A scenario's `estimator`
/// keys (scenario.cpp), a log's `# ekf:` header line (uwb_log.cpp) and `relsafe replay`'s options all go
/// through these (docs/parameters.md, docs/replay.md).
///
/// | key | values | EkfConfig field |
/// |---|---|---|
/// | prediction | euler_thesis, exact_se2 | prediction |
/// | process_noise | per_step (with Q), continuous (with linear, angular) | process_noise, Q, noise_density |
/// | Q | ≥ 0: one number (times I₆) or the 6 diagonal entries (per_step) | Q |
/// | linear, angular | [robot 1, robot 2] densities ≥ 0 (m²/s, rad²/s) | noise_density |
/// | V | > 0 m², times I | range_variance |
/// | common_mode | ≥ 0 m² | common_mode_variance |
/// | update | joint, sequential | update |
/// | bias | none, constant (offset), affine (offset, slope) per pair | bias |
/// | beta | ≥ 0 | beta |
/// | P0 | > 0: one number (times I₃) or the 3 diagonal entries | (the prior covariance) |
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "relsafe/core/ekf.hpp"

namespace relsafe {

/// Largest variance (m²), density (m²/s, rad²/s), |bias offset| (m) and bias slope an option may be: physical
/// magnitudes, so that the filter's arithmetic stays finite.
inline constexpr double kMaxEstimatorVariance = 1e6;
inline constexpr double kMaxBiasOffset = 1e3;
inline constexpr double kMaxBiasSlope = 1e3;

const char* ekf_prediction_name(EkfPrediction p);
const char* process_noise_name(ProcessNoise p);
const char* ekf_update_name(EkfUpdate u);
const char* range_bias_name(RangeBias::Kind k);
std::optional<EkfPrediction> ekf_prediction_from_name(std::string_view name);
std::optional<ProcessNoise> process_noise_from_name(std::string_view name);
std::optional<EkfUpdate> ekf_update_from_name(std::string_view name);
std::optional<RangeBias::Kind> range_bias_from_name(std::string_view name);

/// The words of the messages: "euler_thesis or exact_se2", ...
inline constexpr const char* kPredictionNames = "euler_thesis or exact_se2";
inline constexpr const char* kProcessNoiseNames = "per_step or continuous";
inline constexpr const char* kUpdateNames = "joint or sequential";
inline constexpr const char* kBiasNames = "none, constant or affine";

/// Checks of one value: nullptr when it is allowed, else what was expected ("a number > 0 and <= 1e+06").
const char* check_variance(double v);              ///< V, P0: > 0
const char* check_nonnegative_variance(double v);  ///< Q, densities, common_mode: >= 0
const char* check_beta(double v);                  ///< >= 0 (and <= kMaxEstimatorVariance)
const char* check_bias_offset(double v);           ///< |c| <= kMaxBiasOffset
const char* check_bias_slope(double v);            ///< -1 < s <= kMaxBiasSlope

/// A partial estimator setting: each unset field keeps what the configuration had.
struct EstimatorSpec {
  std::optional<EkfPrediction> prediction;
  std::optional<ProcessNoise> process_noise;
  std::optional<Eigen::Matrix<double, 6, 1>> Q;  ///< per_step: the diagonal of Q
  std::optional<std::array<double, 2>> linear;   ///< continuous: q_lin of [robot 1, robot 2] (robot 1's view)
  std::optional<std::array<double, 2>> angular;  ///< continuous: q_ang of [robot 1, robot 2]
  std::optional<double> V;
  std::optional<double> common_mode;
  std::optional<EkfUpdate> update;
  std::optional<RangeBias::Kind> bias;
  std::vector<double> bias_offset, bias_slope;  ///< one value (every pair) or one per pair, layout order
  std::optional<Vec3> P0;                       ///< the diagonal of P̂₀
  std::optional<double> beta;

  bool empty() const;
  /// This spec with every field that `over` sets replaced by `over`'s.
  EstimatorSpec overridden_by(const EstimatorSpec& over) const;
  /// nullptr, or a message "expected ..." when a noise key does not fit the process noise in effect
  /// (`effective`: this spec's, else the configuration's): Q only with per_step, linear and angular only with
  /// continuous.
  const char* check_keys(ProcessNoise effective) const;
  /// nullptr, or what is wrong with the bias lists for `num_ranges` pairs (sizes, a kind without its lists).
  const char* check_bias(int num_ranges) const;
};

/// Applies `spec` to `cfg` and `P0` (robot 1's view; the bias lists broadcast to `num_ranges` pairs).
/// Precondition: spec.check_bias(num_ranges) == nullptr.
void apply_estimator_spec(const EstimatorSpec& spec, int num_ranges, EkfConfig& cfg, Mat3& P0);

/// The configuration replay uses for a log that does not say how it was filtered: the recommended
/// continuous-time estimator (EkfConfig::continuous_time with the default densities, exact prediction,
/// sequential update): its prediction and process noise do not depend on the row rate.
EkfConfig recommended_log_estimator();

/// The spec that gives `cfg` and `P0` when applied to the thesis's defaults (every field set; Q and P0 by
/// their diagonals, which is all a scenario can set). Used to write a log's `# ekf:` header line.
EstimatorSpec estimator_spec_of(const EkfConfig& cfg, const Mat3& P0);

}  // namespace relsafe
