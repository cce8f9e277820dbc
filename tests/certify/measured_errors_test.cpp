// Certifying with measured errors (measured_errors.hpp): the binomial order-statistic rank by its
// definition, the bound's coverage on independent draws, the thinning of correlated errors, the
// parameter set the numbers go into, and the statements that follow.
#include "relsafe/certify/measured_errors.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "relsafe/core/random.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/testing/bundled.hpp"

namespace relsafe::certify {
namespace {

/// P(Binomial(n, q) < k) by direct summation of the probabilities.
double binomial_cdf_below(long long n, double q, long long k) {
  double s = 0.0;
  for (long long i = 0; i < k && i <= n; ++i)
    s += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) + i * std::log(q) +
                  (n - i) * std::log1p(-q));
  return s;
}

TEST(MeasuredErrors, OrderStatisticRankIsTheSmallestThatHolds) {
  for (const auto& [n, q, c] : {std::tuple{100LL, 0.9, 0.95}, std::tuple{1000LL, 0.99, 0.95},
                                std::tuple{500LL, 0.5, 0.99}, std::tuple{5000LL, 0.99, 0.9}}) {
    const long long k = binomial_order_statistic_rank(n, q, c);
    ASSERT_LE(k, n);
    EXPECT_GE(binomial_cdf_below(n, q, k), c - 1e-12);
    EXPECT_LT(binomial_cdf_below(n, q, k - 1), c);
  }
  // Too few values: with n = 298 even the maximum is not a 95 % bound on the 0.99-quantile (1 − 0.99^298 < 0.95).
  EXPECT_EQ(binomial_order_statistic_rank(298, 0.99, 0.95), 299);
  EXPECT_EQ(binomial_order_statistic_rank(299, 0.99, 0.95), 299);
}

/// A replay.json with one view whose error sample is `x`.
nlohmann::json replay_with(const std::vector<double>& x) {
  nlohmann::json v = {
      {"view", 1}, {"ground_truth_rows", x.size()}, {"error_sample", {{"stride_rows", 1}, {"values", x}}}};
  return {{"command", "replay"}, {"views", {v}}};
}

// On independent draws the bound covers the true quantile in at least the stated share of samples (a
// unit exponential: ξ_0.9 = ln 10), and the moment bounds cover E = 1 and E² = 2 about as often.
TEST(MeasuredErrors, BoundsCoverTheTruthOnIndependentDraws) {
  Rng rng(2024);
  const MeasuredErrorOptions opt{0.9, 0.9, 0.05};
  int covered = 0, m1_covered = 0, trials = 400;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> x(300);
    for (double& v : x) v = -std::log(1.0 - rng.uniform01());
    const auto m = measured_errors_from_replay(replay_with(x), "r.json", opt);
    ASSERT_EQ(m.size(), 1u);
    EXPECT_LE(m[0].thinning_lag, 2) << "independent draws need (almost) no thinning";
    covered += m[0].gamma_upper >= std::log(10.0);
    m1_covered += m[0].m1_upper >= 1.0;
  }
  EXPECT_GE(covered, 0.9 * trials - 3 * std::sqrt(trials * 0.09));
  EXPECT_GE(m1_covered, 0.9 * trials - 3 * std::sqrt(trials * 0.09));
  EXPECT_LE(covered, trials - 5) << "a bound, not the maximum every time";
}

TEST(MeasuredErrors, CorrelatedErrorsAreThinned) {
  Rng rng(7);
  std::vector<double> x(4000);
  double a = 0.0;
  for (double& v : x) v = std::abs(a = 0.95 * a + std::sqrt(1 - 0.95 * 0.95) * rng.normal());  // AR(1)
  const auto m = measured_errors_from_replay(replay_with(x), "r.json", {});
  EXPECT_GT(m[0].lag1_autocorrelation, 0.8);
  EXPECT_GT(m[0].thinning_lag, 10);
  EXPECT_LT(m[0].n, 400);
}

TEST(MeasuredErrors, TheSetTakesTheNumbersAndSaysWhatFollows) {
  const ParameterSet ps = load_parameter_set(testing::example_path("params/hexagon-6.yaml"));
  std::vector<double> x(2000);
  Rng rng(3);
  for (double& v : x) v = 0.35 * rng.uniform01();  // γ near 0.35 m, above the set's 0.2
  const auto m = measured_errors_from_replay(replay_with(x), "r.json", {});
  const ParameterSet measured = with_measured_errors(ps, m, "r.json");
  EXPECT_EQ(measured.gamma[0], m[0].gamma_upper);
  EXPECT_EQ(measured.gamma[1], ps.gamma[1]) << "only the measured robot's gamma";
  EXPECT_EQ(measured.m1, m[0].m1_upper);
  EXPECT_GT(m[0].gamma_upper, m[0].gamma_empirical);
  const MeasuredErrorReport r = report_measured_errors(ps, m, "r.json", {});
  ASSERT_FALSE(r.sentences.empty());
  EXPECT_NE(r.sentences[0].find("exceeds the set's gamma"), std::string::npos) << r.sentences[0];
  bool said = false;
  for (const auto& f : r.findings)
    if (f.family == Family::prop2 && f.cannot_keep_2R) said = true;
  EXPECT_TRUE(said) << "prop2 with gamma 0.35 m and 2R = 0.5 m";
  EXPECT_NE(to_json(r).dump().find("cannot keep 2R: its QP has no admissible input below"), std::string::npos);
  // Too few values for the bound: refused with the key named.
  try {
    with_measured_errors(ps, measured_errors_from_replay(replay_with(std::vector<double>(50, 0.1)), "r.json", {}),
                         "r.json");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "views[0].error_sample");
  }
  EXPECT_THROW(measured_errors_from_replay(nlohmann::json{{"command", "simulate"}}, "r.json", {}), InputError);
}

}  // namespace
}  // namespace relsafe::certify
