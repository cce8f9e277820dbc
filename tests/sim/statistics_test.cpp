// The one statistics header (relsafe/sim/statistics.hpp): the quantile definition on small samples
// worked by hand, the bounded-memory sketch against the exact quantile (exact while small, within its
// stated resolution beyond, independent of the order of the values), the streaming mean / RMS, and the
// χ² quantiles and NEES band against reference values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "relsafe/core/random.hpp"
#include "relsafe/sim/statistics.hpp"

namespace relsafe {
namespace {

TEST(Quantile, IsTheNearestRankOrderStatistic) {
  std::vector<double> v{5, 1, 4, 2, 3};  // sorted: 1 2 3 4 5
  EXPECT_EQ(quantile(v, 0.5), 3);        // ⌈2.5⌉ = 3rd
  EXPECT_EQ(quantile(v, 0.2), 1);        // ⌈1.0⌉ = 1st: at least 20 % at or below
  EXPECT_EQ(quantile(v, 0.21), 2);
  EXPECT_EQ(quantile(v, 0.0), 1);
  EXPECT_EQ(quantile(v, 1.0), 5);
  std::vector<double> even{4, 1, 3, 2};
  EXPECT_EQ(quantile(even, 0.5), 2) << "the lower median for even n";
  EXPECT_EQ(quantile(even, 0.95), 4);
  std::vector<double> none;
  EXPECT_TRUE(std::isnan(quantile(none, 0.5)));
  EXPECT_EQ(quantile_rank(20, 0.95), 18u);
  EXPECT_THROW(quantile_rank(3, 1.5), std::invalid_argument);
}

TEST(RunningStats, MeanRmsMinMax) {
  RunningStats s;
  EXPECT_TRUE(std::isnan(s.mean()));
  for (double x : {3.0, -4.0, 1.0}) s.add(x);
  EXPECT_EQ(s.count(), 3);
  EXPECT_DOUBLE_EQ(s.mean(), 0.0);
  EXPECT_DOUBLE_EQ(s.rms(), std::sqrt(26.0 / 3.0));
  EXPECT_EQ(s.min(), -4.0);
  EXPECT_EQ(s.max(), 3.0);
}

std::vector<double> wide_sample(std::size_t n, std::uint64_t seed) {
  // Log-normal magnitudes over many decades, both signs, exact zeros and ties.
  Rng rng(seed);
  std::vector<double> v;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = rng.uniform01();
    if (u < 0.02) v.push_back(0.0);
    else if (u < 0.04) v.push_back(1.5);
    else v.push_back((u < 0.3 ? -1.0 : 1.0) * std::exp(6.0 * rng.normal()));
  }
  return v;
}

TEST(QuantileSketch, ExactWhileSmall) {
  const std::vector<double> v = wide_sample(QuantileSketch::kExactCapacity, 3);
  QuantileSketch s;
  for (double x : v) s.add(x);
  EXPECT_TRUE(s.exact());
  for (double q : {0.0, 0.01, 0.5, 0.95, 0.99, 1.0}) {
    std::vector<double> copy = v;
    EXPECT_EQ(s.quantile(q), quantile(copy, q)) << "q = " << q;
  }
  EXPECT_EQ(s.max(), *std::max_element(v.begin(), v.end()));
}

TEST(QuantileSketch, BeyondCapacityWithinTheStatedResolutionAndOrderFree) {
  std::vector<double> v = wide_sample(3 * QuantileSketch::kExactCapacity + 17, 4);
  v.push_back(std::numeric_limits<double>::quiet_NaN());  // not counted
  QuantileSketch s, shuffled;
  for (double x : v) s.add(x);
  std::vector<double> w = v;
  std::shuffle(w.begin(), w.end(), std::mt19937_64(5));
  for (double x : w) shuffled.add(x);
  EXPECT_FALSE(s.exact());
  EXPECT_EQ(s.count(), static_cast<std::int64_t>(v.size()) - 1);
  v.pop_back();
  for (double q : {0.0, 0.001, 0.1, 0.25, 0.5, 0.75, 0.95, 0.99, 0.999, 1.0}) {
    std::vector<double> copy = v;
    const double exact = quantile(copy, q), got = s.quantile(q);
    EXPECT_GE(got, exact) << "q = " << q;
    EXPECT_LE(got - exact, std::ldexp(std::abs(exact), -8)) << "q = " << q;
    EXPECT_EQ(got, shuffled.quantile(q)) << "the order of the values must not matter";
  }
}

TEST(QuantileSketch, ExtremesAndEmpty) {
  QuantileSketch s;
  EXPECT_TRUE(std::isnan(s.quantile(0.5)));
  for (std::size_t i = 0; i <= QuantileSketch::kExactCapacity; ++i) s.add(i % 2 ? 1e-300 : 1e300);
  EXPECT_FALSE(s.exact());
  EXPECT_EQ(s.quantile(0.25), 1e-300) << "below 2^-64: counted as 0, clamped into [min, max]";
  EXPECT_EQ(s.quantile(1.0), 1e300) << "above 2^64: the exact max";
  QuantileSketch z;
  for (std::size_t i = 0; i <= QuantileSketch::kExactCapacity; ++i) z.add(i % 2 ? 0.0 : -1e-300);
  EXPECT_EQ(z.quantile(0.9), 0.0);
}

TEST(Chi2, ReferenceQuantiles) {
  // Reference values (Abramowitz & Stegun Table 26.8 / any statistics package).
  EXPECT_NEAR(chi2_quantile(0.95, 3), 7.814728, 1e-6);
  EXPECT_NEAR(chi2_quantile(0.5, 1), 0.454936, 1e-6);
  EXPECT_NEAR(chi2_quantile(0.5, 3), 2.365974, 1e-6);
  EXPECT_NEAR(chi2_quantile(0.025, 30), 16.790772, 1e-5);
  EXPECT_NEAR(chi2_quantile(0.975, 30), 46.979242, 1e-5);
  EXPECT_NEAR(chi2_quantile(0.025, 300), 253.912, 1e-3);
  EXPECT_NEAR(chi2_quantile(0.975, 300), 349.874, 1e-3);
  EXPECT_NEAR(chi2_cdf(7.814728, 3), 0.95, 1e-7);
  EXPECT_NEAR(regularized_gamma_p(1.0, 2.0), 1.0 - std::exp(-2.0), 1e-14);
  const NeesBand b = anees_band(3, 100);
  EXPECT_NEAR(b.lo, 2.53912, 1e-5);
  EXPECT_NEAR(b.hi, 3.49874, 1e-5);
  EXPECT_THROW(chi2_quantile(1.0, 3), std::invalid_argument);
  EXPECT_THROW(anees_band(3, 0), std::invalid_argument);
}

TEST(Chi2, BandOfALongLogIsTheNormalLimit) {
  // For M = 2 million samples of χ²(3), the mean is ≈ N(3, 6/M): the band is 3 ± 1.959964·√(6/M) up
  // to the skew of the mean, √(8/(3M)), which moves both ends by about 1e-6.
  const std::int64_t m = 2'000'000;
  const NeesBand b = anees_band(3, m);
  const double half = 1.959963984540054 * std::sqrt(6.0 / static_cast<double>(m));
  EXPECT_NEAR(b.lo, 3.0 - half, 1e-5);
  EXPECT_NEAR(b.hi, 3.0 + half, 1e-5);
  EXPECT_LT(b.lo, b.hi);
}

TEST(BinomialInterval, ClopperPearsonHasClosedFormsAtTheEnds) {
  // k = 0: hi = 1 − (α/2)^{1/n}; k = n: lo = (α/2)^{1/n} (both tails are one binomial term).
  for (const std::int64_t n : {1, 10, 250}) {
    const double a2 = 0.025, root = std::pow(a2, 1.0 / static_cast<double>(n));
    const auto none = binomial_interval(0, n, 0.95, BinomialIntervalMethod::clopper_pearson);
    EXPECT_EQ(none.lo, 0.0);
    EXPECT_NEAR(none.hi, 1.0 - root, 1e-12) << n;
    const auto all = binomial_interval(n, n, 0.95, BinomialIntervalMethod::clopper_pearson);
    EXPECT_NEAR(all.lo, root, 1e-12) << n;
    EXPECT_EQ(all.hi, 1.0);
  }
  // Reference: 3 of 20 at 95 % is [0.03207, 0.37893] (R's binom.test).
  const auto mid = binomial_interval(3, 20, 0.95, BinomialIntervalMethod::clopper_pearson);
  EXPECT_NEAR(mid.lo, 0.032071, 1e-6);
  EXPECT_NEAR(mid.hi, 0.378927, 1e-6);
}

TEST(BinomialInterval, WilsonMatchesTheScoreFormula) {
  // 5 of 10 at 95 %: centre 1/2, half-width z √(2.5 + z²/4) / (10 + z²) with z = 1.959964.
  const double z = 1.959963984540054, z2 = z * z;
  const auto w = binomial_interval(5, 10, 0.95, BinomialIntervalMethod::wilson);
  const double half = z * std::sqrt(2.5 + 0.25 * z2) / (10.0 + z2);
  EXPECT_NEAR(w.lo, 0.5 - half, 1e-9);
  EXPECT_NEAR(w.hi, 0.5 + half, 1e-9);
  for (const std::int64_t k : {0, 1, 7, 40}) {
    const auto c = binomial_interval(k, 40, 0.9, BinomialIntervalMethod::wilson);
    const double p = static_cast<double>(k) / 40.0;
    EXPECT_LE(c.lo, p);
    EXPECT_GE(c.hi, p);
  }
  EXPECT_THROW(binomial_interval(3, 2, 0.95, BinomialIntervalMethod::wilson), std::invalid_argument);
  EXPECT_THROW(binomial_interval(0, 0, 0.95, BinomialIntervalMethod::clopper_pearson), std::invalid_argument);
}

}  // namespace
}  // namespace relsafe
