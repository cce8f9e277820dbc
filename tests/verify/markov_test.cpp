// markov.hpp: Theorem 6's Markov step. The Gaussian tail against closed forms and its error bound,
// the worst case over a moment class against brute-force searches over discrete laws, Markov's bound
// above both, and the reference numbers of the Example 1 set.
#include "relsafe/verify/markov.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <numbers>

#include "relsafe/sim/params.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/testing/generators.hpp"
#include "relsafe/testing/bundled.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::verify;

TEST(GaussianTail, IsotropicIsRayleigh) {
  // ‖e‖ is Rayleigh(σ): P(‖e‖ > r) = exp(−r²/2σ²), E‖e‖ = σ√(π/2).
  for (double sigma : {0.05, 0.3, 2.0})
    for (double r : {0.0, 0.1, 0.5, 1.5}) {
      const TailProbability t = gaussian_norm_tail(sigma * sigma * Mat2::Identity(), r);
      EXPECT_NEAR(t.value, std::exp(-r * r / (2 * sigma * sigma)), 1e-14 + t.error_bound);
      EXPECT_LT(t.error_bound, 1e-9);
    }
  const TailProbability m = gaussian_norm_mean(0.09 * Mat2::Identity());
  EXPECT_NEAR(m.value, 0.3 * std::sqrt(std::numbers::pi / 2), 1e-12);
}

TEST(GaussianTail, DegenerateCovarianceIsHalfNormal) {
  // e = (x, 0), x ~ N(0, σ²): P(|x| > r) = erfc(r/(σ√2)).
  const double sigma = 0.4;
  Mat2 P = Mat2::Zero();
  P(0, 0) = sigma * sigma;
  for (double r : {0.1, 0.4, 1.0}) {
    const TailProbability t = gaussian_norm_tail(P, r, 1 << 18);
    EXPECT_NEAR(t.value, std::erfc(r / (sigma * std::sqrt(2.0))), t.error_bound + 1e-12) << r;
  }
}

RC_GTEST_PROP(GaussianTail, StatedErrorBoundHolds, ()) {
  // A coarse quadrature is within its stated bound of a fine one (itself within its own bound).
  const double l1 = *relsafe::testing::real_in(0.001, 1.0), l2 = *relsafe::testing::real_in(0.001, 1.0);
  const double th = *relsafe::testing::heading();
  const Mat2 R = rotation(th);
  const Mat2 P = R * Eigen::Vector2d(l1, l2).asDiagonal() * R.transpose();
  const double r = *relsafe::testing::real_in(0.0, 3.0);
  const TailProbability coarse = gaussian_norm_tail(P, r, 16);
  const TailProbability fine = gaussian_norm_tail(P, r, 1 << 14);
  RC_ASSERT(std::abs(coarse.value - fine.value) <= coarse.error_bound + fine.error_bound);
  RC_ASSERT(fine.value >= 0.0 && fine.value <= 1.0);
}

TEST(GaussianTail, MatchesMonteCarlo) {
  Mat2 P;
  P << 0.05, 0.02, 0.02, 0.01;
  const double r = 0.25;
  const TailProbability t = gaussian_norm_tail(P, r);
  Rng rng(3);
  const Mat2 L = P.llt().matrixL();
  const int n = 400000;
  int over = 0;
  for (int k = 0; k < n; ++k) over += (L * Vec2(rng.normal(), rng.normal())).norm() > r ? 1 : 0;
  const double p = static_cast<double>(over) / n;
  EXPECT_NEAR(t.value, p, 5.0 * std::sqrt(p * (1 - p) / n));
}

TEST(WorstCaseTail, Regimes) {
  const double m1 = 0.125, m2 = 0.02;  // σ² = 0.004375, m2/m1 = 0.16
  EXPECT_EQ(worst_case_tail(m1, m2, 0.1).sup, 1.0);
  EXPECT_NEAR(worst_case_tail(m1, m2, 0.14).sup, m1 / 0.14, 1e-15);
  const WorstCaseTail c = worst_case_tail(m1, m2, 0.4);
  const double var = m2 - m1 * m1;
  EXPECT_NEAR(c.sup, var / (var + (0.4 - m1) * (0.4 - m1)), 1e-15);
  // The extremal two-point law has the moments and puts mass c.sup at t.
  const auto& d = c.extremal;
  EXPECT_NEAR((1 - d.p_high) * d.low + d.p_high * d.high, m1, 1e-15);
  EXPECT_NEAR((1 - d.p_high) * d.low * d.low + d.p_high * d.high * d.high, m2, 1e-15);
  EXPECT_GE(d.low, 0.0);
  // Continuity where Markov's regime meets Cantelli's (t = m2/m1).
  EXPECT_NEAR(worst_case_tail(m1, m2, m2 / m1 - 1e-12).sup, worst_case_tail(m1, m2, m2 / m1).sup, 1e-9);
}

RC_GTEST_PROP(WorstCaseTail, NoThreePointLawWithTheSameMomentsExceedsIt, ()) {
  // A random law of r ≥ 0 on three points; the worst case over its moment class bounds its tail.
  std::array<double, 3> x{}, w{};
  double total = 0.0;
  for (int i = 0; i < 3; ++i) {
    x[static_cast<std::size_t>(i)] = *relsafe::testing::real_in(0.0, 2.0);
    w[static_cast<std::size_t>(i)] = *relsafe::testing::real_in(0.01, 1.0);
    total += w[static_cast<std::size_t>(i)];
  }
  double m1 = 0.0, m2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    w[k] /= total;
    m1 += w[k] * x[k];
    m2 += w[k] * x[k] * x[k];
  }
  RC_PRE(m1 > 1e-6 && m2 - m1 * m1 > 1e-9);
  const double t = *relsafe::testing::real_in(0.0, 2.5);
  double p = 0.0;
  for (int i = 0; i < 3; ++i) p += x[static_cast<std::size_t>(i)] > t ? w[static_cast<std::size_t>(i)] : 0.0;
  RC_ASSERT(p <= worst_case_tail(m1, m2, t).sup + 1e-9);
  RC_ASSERT(p <= worst_case_tail_bounded_moments(m1, m2, t) + 1e-9);
}

TEST(MarkovStep, Example1SetNumbers) {
  const ParameterSet ps = relsafe::testing::bundled("example1");
  const MarkovReport m = analyze_markov_step(ps.condition_params(0));
  // E Γ₁ = k_b m1 + wα(m2 + 4R m1) = 0.125 + (0.02 + 0.25) = 0.395; z* = (2/η)·0.395 = 1.58.
  EXPECT_NEAR(m.expected_gamma1, 0.395, 1e-15);
  EXPECT_NEAR(m.z, 1.58, 1e-14);
  EXPECT_NEAR(m.markov_bound, 0.25, 1e-15);
  // Γ₁(r) = r² + 3r = 1.58.
  EXPECT_NEAR(m.r_threshold * m.r_threshold + 3 * m.r_threshold, 1.58, 1e-12);
  EXPECT_LT(m.worst_case.sup, m.eta_half);
  EXPECT_LT(m.gaussian.value, m.worst_case.sup);
  EXPECT_NEAR(m.gaussian.value, std::exp(-m.r_threshold * m.r_threshold / (2 * 0.01)), 1e-12);
  EXPECT_GT(m.conservatism_worst_case, 1.0);
}

RC_GTEST_PROP(MarkovStep, MarkovBoundsTheWorstCaseForAnySet, ()) {
  ConditionParams<double> c = *relsafe::testing::condition_params();
  const MarkovReport m = analyze_markov_step(c);
  RC_ASSERT(std::abs(m.markov_bound - c.eta / 2) < 1e-12);
  RC_ASSERT(m.worst_case.sup <= m.markov_bound + 1e-12);
  RC_ASSERT(m.worst_case_bounded <= m.markov_bound + 1e-12);
  RC_ASSERT(m.gaussian.value <= 1.0);
}

TEST(MarkovStep, FromACovariance) {
  Mat2 P;
  P << 0.01, 0.002, 0.002, 0.005;
  ConditionParams<double> c{};
  c.R = 0.5;
  c.alpha = 0.5;
  c.w = 0.5;
  c.kb = 0.7072;
  c.eta = 0.5;
  const MarkovReport m = analyze_markov_step(c, P);
  EXPECT_NEAR(m.m2, 0.015, 1e-15);
  EXPECT_NEAR(m.m1, std::sqrt(0.015), 1e-15);  // the filter's Jensen bound
  EXPECT_EQ(m.covariance_source, "given");
  EXPECT_LT(m.gaussian_m1, m.m1);  // E‖e‖ < √E‖e‖²
  EXPECT_LE(m.worst_case_gaussian_moments.sup, m.markov_bound);
}

}  // namespace
