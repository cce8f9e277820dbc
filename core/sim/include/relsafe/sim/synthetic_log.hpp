#pragma once
/// @file synthetic_log.hpp
/// A synthetic UWB log with the properties of a real two-robot recording (docs/bring-your-own-data.md):
/// differential-drive robots turning at up to max_turn_rate, N antennas each (the parameter set's tags),
/// ranges at sample_rate averaged over windows (one row per window, time-stamped at its middle), a
/// distance-dependent bias plus a constant per pair, errors correlated across the pairs (a common-mode
/// term shared by all pairs of a sample and a term per pair, both first-order Gauss–Markov in time, plus
/// white sample noise), mocap-like ground truth (both world poses with small noise) and odometry
/// derived from the true poses (twist_between) with noise. Every draw comes from `seed`.
///
/// The error model of one 50 Hz sample of pair k at true range d:
///     d̃ = max(0, d + b(d) + o_k + c(t) + u_k(t) + w),   b(d) piecewise linear between (d_near, b_near) and
///     (d_far, b_far), constant outside; o_k ~ N(0, pair_sigma²) once; c, u_k Gauss–Markov with time
///     constant τ and stationary variances ρσ² and (1 − ρ)σ² (so two pairs' errors correlate by ρ);
///     w ~ N(0, sample_sigma²) per sample.
/// The optional std_n_m columns hold the standard deviation of the row's error apart from the
/// common-mode term: √(s²/n + (1 − ρ)σ²), s² the sample variance of the window's n samples.
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include "relsafe/sim/params.hpp"

namespace relsafe {

struct SyntheticLogSpec {
  std::string params_file;  ///< the parameter set (tags, R), as resolved from the spec's directory
  double duration = 300.0;  ///< s
  std::uint64_t seed = 1;
  double row_rate = 1.0;                      ///< rows per second
  double window = 1.0;                        ///< s averaged per row (≤ 1/row_rate)
  double sample_rate = 50.0;                  ///< range samples per second
  double arena = 3.0;                         ///< waypoints in [−arena, arena]² (m)
  double speed_min = 0.15, speed_max = 0.45;  ///< m/s, drawn per waypoint
  double max_turn_rate = 1.396;               ///< rad/s (80°/s)
  double keep_apart = 0.55;          ///< m: a robot heading towards the other within keep_apart + 0.5 m drives away
  double encounter_period = 60.0;    ///< s between encounters (robot 2 drives alongside robot 1); 0 = none
  double encounter_duration = 15.0;  ///< s
  double encounter_offset = 0.6;     ///< m to robot 1's left during an encounter
  double bias_near_distance = 1.0, bias_near = -0.26;      ///< b(d) at and below d_near (m)
  double bias_far_distance = 5.0, bias_far = -0.09;        ///< b(d) at and beyond d_far (m)
  double pair_sigma = 0.02;                                ///< std of the constant per-pair offset o_k (m)
  double error_sigma = 0.08;                               ///< stationary std of c + u_k (m)
  double correlation = 0.4;                                ///< ρ: the common-mode share of the variance
  double time_constant = 2.0;                              ///< τ of c and u_k (s)
  double sample_sigma = 0.05;                              ///< white noise per sample (m)
  double odometry_linear = 0.02, odometry_angular = 0.02;  ///< std of the row twists' errors (m/s, rad/s)
  double mocap_position = 0.002, mocap_heading = 0.005;    ///< std of the truth's errors (m, rad)
  bool std_columns = true;
};

/// Reads a spec file (YAML, docs/bring-your-own-data.md): every key validated (InputError naming the
/// file and the key); `params` relative to the spec's directory.
SyntheticLogSpec load_synthetic_log_spec(const std::string& path);

/// What was generated: rows, the true closest approach and its time.
struct SyntheticLogSummary {
  long long rows = 0;
  double closest_distance = INFINITY, closest_t = 0.0;
  double max_turn_rate = 0.0;  ///< largest |ω| of either robot (rad/s)
};

/// Generates the log: `write` receives the text in pieces (the header first, then one row at a time),
/// `params_ref` goes into the `# params:` line. The memory does not grow with the duration.
SyntheticLogSummary write_synthetic_log(const SyntheticLogSpec& spec, const ParameterSet& ps,
                                        const std::string& params_ref,
                                        const std::function<void(const std::string&)>& write);

}  // namespace relsafe
