#pragma once
// Internal: a scenario's estimator options (estimator_options.hpp) read from its `estimator` mapping.
#include "relsafe/sim/estimator_options.hpp"
#include "yaml_fields.hpp"

namespace relsafe::detail {

/// The keys estimator.prediction, .process_noise, .update, .common_mode, .bias (each validated with its
/// key named; see docs/parameters.md) as a partial setting in robot 1's view of a layout with
/// `num_ranges` pairs, for apply_estimator_spec. `legacy_Q_given`: estimator.Q is present (then
/// process_noise may not give Q again, nor be continuous).
EstimatorSpec read_estimator_options(const Field& e, int num_ranges, bool legacy_Q_given);

/// The keys read_estimator_options reads.
inline constexpr const char* kEstimatorOptionKeys[] = {"prediction", "process_noise", "update", "common_mode", "bias"};

}  // namespace relsafe::detail
