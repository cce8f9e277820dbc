#pragma once
/// @file measured_errors.hpp
/// A safety case from data (docs/certify.md, "Certifying with measured errors"): the estimation errors
/// ‖e‖ that `relsafe replay` measured against ground truth (replay.json's `error_sample`, per view)
/// turned into the numbers the conditions need, with confidence bounds, and what follows for the
/// parameter set.
///
/// - γ at a quantile q: the sample is thinned to nearly independent values (every ℓ-th, ℓ the first lag at
///   which the sample autocorrelation of ‖e‖ falls to max(`max_autocorrelation`, 2/√N) for N values, 2/√N
///   the noise of that estimate for independent values; consecutive rows of a
///   filter's error are strongly correlated, and the bound below needs independent draws). Of the n
///   thinned values, the order statistic X₍ₖ₎ with the smallest k such that P(Binomial(n, q) < k) ≥ 1 − δ
///   is at least the q-quantile of ‖e‖ with confidence 1 − δ, whatever the distribution (the binomial
///   order-statistic bound): P(X₍ₖ₎ < ξ_q) = P(#{X_i < ξ_q} ≥ k) ≤ P(Binomial(n, q) ≥ k) ≤ δ. With too few
///   values (k > n) there is no bound.
/// - E‖e‖ and E‖e‖² (Theorem 6): the thinned sample's means plus z₁₋δ standard errors (one-sided
///   upper confidence limits by the central limit theorem, the thinned values taken as independent).
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "relsafe/core/conditions.hpp"
#include "relsafe/sim/params.hpp"

namespace relsafe::certify {

struct MeasuredErrorOptions {
  double quantile = 0.99;             ///< q of the γ bound, in (0, 1)
  double confidence = 0.95;           ///< 1 − δ of every bound, in (0, 1)
  double max_autocorrelation = 0.05;  ///< thinning: the lag where the autocorrelation falls to this
};

/// One view's measured errors (robot `view`'s estimate).
struct MeasuredErrors {
  int view = 1;
  long long rows = 0;                 ///< replay's statistics rows
  long long sample = 0;               ///< values in replay.json's error_sample
  long long sample_stride = 1;        ///< rows between them
  long long thinning_lag = 1;         ///< ℓ (in sample values)
  long long n = 0;                    ///< thinned values used
  double lag1_autocorrelation = 0.0;  ///< of the error sample
  double quantile = 0.99, confidence = 0.95;
  double gamma_empirical = NAN;        ///< the q-quantile of the thinned values (nearest rank)
  long long order_k = 0;               ///< k of the bound (0: none, too few values)
  double gamma_upper = NAN;            ///< X₍ₖ₎ (NaN without a bound)
  long long min_values_for_bound = 0;  ///< the least n with a bound: ⌈ln δ / ln q⌉
  double m1 = NAN, m1_upper = NAN, m2 = NAN, m2_upper = NAN;
};

/// The smallest k with P(Binomial(n, q) < k) ≥ 1 − δ (1-based; n + 1 when none).
long long binomial_order_statistic_rank(long long n, double q, double confidence);

/// Reads every view of a replay.json (InputError naming `source` and the key on a missing or bad entry)
/// and computes its measured errors.
std::vector<MeasuredErrors> measured_errors_from_replay(const nlohmann::json& replay, const std::string& source,
                                                        const MeasuredErrorOptions& opt);

/// The parameter set with each view's robot's γ replaced by its bound, and E‖e‖, E‖e‖² by the largest
/// upper bounds of the views. Throws InputError (naming `source`) when a view has no γ bound.
ParameterSet with_measured_errors(const ParameterSet& ps, const std::vector<MeasuredErrors>& m,
                                  const std::string& source);

/// What follows: one sentence per comparison (γ measured vs the set's, each family's QP infeasibility
/// radius at the measured numbers vs 2R, "with the errors you measured, <family> cannot keep 2R: its QP
/// has no admissible input below X m" where it is so).
struct MeasuredErrorFinding {
  Family family = Family::prop1;
  int robot = 1;
  double infeasible_radius = 0.0;  ///< worst direction, at the measured numbers
  double two_R = 0.0;
  bool cannot_keep_2R = false;
};
struct MeasuredErrorReport {
  std::string source;
  MeasuredErrorOptions options;
  std::vector<MeasuredErrors> views;
  std::vector<MeasuredErrorFinding> findings;
  std::vector<std::string> sentences;
};
MeasuredErrorReport report_measured_errors(const ParameterSet& original, const std::vector<MeasuredErrors>& m,
                                           const std::string& source, const MeasuredErrorOptions& opt);

nlohmann::json to_json(const MeasuredErrorReport& r);
std::string to_markdown(const MeasuredErrorReport& r);

}  // namespace relsafe::certify
