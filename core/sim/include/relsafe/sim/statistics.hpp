#pragma once
/// @file statistics.hpp
/// The sample statistics of every relsafe report, defined once (docs/statistics.md):
///
/// - **quantile**: the q-quantile of n values is the order statistic x₍ₖ₎ with k = max(⌈q·n⌉, 1)
///   (1-based): the smallest observed value with at least a fraction q of the sample at or below it
///   (nearest rank; Hyndman & Fan's type 1). The median is q = 0.5, the lower median for even n.
/// - **RunningStats**: count, sum, sum of squares, min, max, added one value at a time; mean and RMS
///   from them. Values added in the same order give the same bits.
/// - **QuantileSketch**: quantiles in bounded memory; exact while it holds at most kExactCapacity
///   values, then a histogram with a relative resolution of 2⁻⁸ (see the class).
/// - **the χ² band of an average NEES** (anees_band): the two-sided band in which the mean of M
///   independent χ²(n) values lies with a given confidence, from the exact χ² quantiles (Bar-Shalom,
///   Li & Kirubarajan, "Estimation with Applications to Tracking and Navigation", §5.4.2).
/// - **a binomial proportion's confidence interval** (binomial_interval): k events in n trials, either
///   Clopper–Pearson (exact: the p whose binomial tails equal (1 − c)/2) or Wilson (score interval).
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace relsafe {

/// 0-based index of the q-quantile in a sorted sample of n values: max(⌈q·n⌉, 1) − 1, q ∈ [0, 1].
std::size_t quantile_rank(std::size_t n, double q);

/// The q-quantile (definition above) of `values`; reorders them (nth_element). NaN when empty.
double quantile(std::span<double> values, double q);

/// Count, sum, sum of squares, min and max of a stream of values.
class RunningStats {
 public:
  void add(double x) {
    ++n_;
    sum_ += x;
    sum_sq_ += x * x;
    if (x < min_) min_ = x;
    if (x > max_) max_ = x;
  }
  std::int64_t count() const { return n_; }
  double sum() const { return sum_; }
  double mean() const { return n_ > 0 ? sum_ / static_cast<double>(n_) : std::numeric_limits<double>::quiet_NaN(); }
  /// Σx²/n.
  double mean_square() const {
    return n_ > 0 ? sum_sq_ / static_cast<double>(n_) : std::numeric_limits<double>::quiet_NaN();
  }
  /// √(Σx²/n): the root mean square.
  double rms() const;
  double min() const { return n_ > 0 ? min_ : std::numeric_limits<double>::quiet_NaN(); }
  double max() const { return n_ > 0 ? max_ : std::numeric_limits<double>::quiet_NaN(); }

 private:
  std::int64_t n_ = 0;
  double sum_ = 0.0, sum_sq_ = 0.0;
  double min_ = std::numeric_limits<double>::infinity(), max_ = -std::numeric_limits<double>::infinity();
};

/// Quantiles of a stream of values in bounded memory (at most 2.5 MiB).
///
/// While it has seen at most kExactCapacity values it keeps them and quantile() is exact. Beyond
/// that it keeps a histogram instead: each binade [2ᵉ, 2ᵉ⁺¹) of magnitudes, e = −64..63, is cut into
/// 256 buckets by the top 8 bits of the mantissa, for either sign. quantile() then returns the upper
/// edge of the bucket holding the order statistic, clamped into [min, max]: never below the exact
/// value x and at most 2⁻⁸|x| above it (0.39 %). Magnitudes below 2⁻⁶⁴ count as 0; above 2⁶⁴ the
/// result is the exact max (or, for large negative values, −2⁶⁴). NaN values are not counted.
/// The result depends only on the multiset of values added, not on their order.
class QuantileSketch {
 public:
  static constexpr std::size_t kExactCapacity = std::size_t{1} << 18;

  void add(double x);
  /// Values counted (NaN excluded).
  std::int64_t count() const { return n_; }
  /// True while quantile() is exact.
  bool exact() const { return buckets_.empty(); }
  /// The q-quantile (definition above), q ∈ [0, 1]; NaN when empty.
  double quantile(double q);
  double min() const { return n_ > 0 ? min_ : std::numeric_limits<double>::quiet_NaN(); }
  double max() const { return n_ > 0 ? max_ : std::numeric_limits<double>::quiet_NaN(); }

 private:
  void to_histogram();
  void count_in_histogram(double x);
  std::int64_t n_ = 0;
  double min_ = std::numeric_limits<double>::infinity(), max_ = -std::numeric_limits<double>::infinity();
  std::vector<double> values_;
  std::vector<std::uint64_t> buckets_;  ///< empty while exact
};

/// P(a, x) = γ(a, x)/Γ(a), the regularized lower incomplete gamma function (series / continued fraction,
/// relative accuracy about 1e-14 for moderate a; about 1e-16·a absolute in the exponent for large a).
double regularized_gamma_p(double a, double x);
/// F(x) of χ²(dof).
double chi2_cdf(double x, double dof);
/// The p-quantile of χ²(dof), p ∈ (0, 1), by bisection on chi2_cdf to 1e-12 relative.
double chi2_quantile(double p, double dof);

/// How binomial_interval bounds a proportion.
enum class BinomialIntervalMethod { clopper_pearson, wilson };

struct ProportionInterval {
  double lo = 0.0;
  double hi = 1.0;
};

/// Two-sided interval at `confidence` ∈ (0, 1) for the proportion of k events in n ≥ 1 trials (0 ≤ k ≤ n).
/// Clopper–Pearson: lo solves P(X ≥ k | lo) = (1 − c)/2 (lo = 0 for k = 0), hi solves P(X ≤ k | hi) =
/// (1 − c)/2 (hi = 1 for k = n), X ~ Bin(n, p), by bisection on the binomial tails to 1e-14. Wilson:
/// (k + z²/2 ± z √(k(n − k)/n + z²/4)) / (n + z²) with z the normal (1 + c)/2-quantile, z² = χ²₁ quantile.
ProportionInterval binomial_interval(std::int64_t k, std::int64_t n, double confidence, BinomialIntervalMethod method);

struct NeesBand {
  double lo = 0.0;
  double hi = 0.0;
};
/// Band of the average of `samples` independent χ²(dof) NEES values at confidence `confidence`:
/// [χ²_{dof·M}((1−c)/2)/M, χ²_{dof·M}((1+c)/2)/M] with M = samples.
NeesBand anees_band(int dof, std::int64_t samples, double confidence = 0.95);

}  // namespace relsafe
