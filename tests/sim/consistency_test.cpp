// NEES statistics and their χ² band (core/consistency.hpp): reference quantiles, a well-tuned linear
// Kalman filter whose NEES must lie in its band, and a mis-tuned one that must not.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "relsafe/sim/consistency.hpp"
#include "relsafe/core/random.hpp"

namespace relsafe {
namespace {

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
}

/// x_{k+1} = x_k + w, z_k = x_k + v in R³: the Kalman filter is exact, so its NEES is χ²(3).
/// `V_filter` is the measurement variance the filter believes (the truth uses V_true).
std::vector<double> linear_campaign(int runs, int steps, double V_true, double V_filter, std::vector<double>& all) {
  using M3 = Eigen::Matrix3d;
  using V3 = Eigen::Vector3d;
  const double Q = 0.01;
  std::vector<double> anees(static_cast<std::size_t>(steps), 0.0);
  for (int r = 0; r < runs; ++r) {
    Rng rng(run_seed(77, static_cast<std::uint64_t>(r)));
    auto gauss = [&](double var) -> V3 { return V3(rng.normal(), rng.normal(), rng.normal()) * std::sqrt(var); };
    M3 P = M3::Identity();
    V3 x = gauss(1.0), xh = V3::Zero();
    for (int k = 0; k < steps; ++k) {
      x += gauss(Q);
      P += Q * M3::Identity();
      const V3 z = x + gauss(V_true);
      const M3 S = P + V_filter * M3::Identity();
      const M3 K = P * S.inverse();
      xh += K * (z - xh);
      P = (M3::Identity() - K) * P;
      const V3 e = x - xh;
      const double nees = e.dot(P.ldlt().solve(e));
      anees[static_cast<std::size_t>(k)] += nees / runs;
      all.push_back(nees);
    }
  }
  return anees;
}

TEST(Nees, WellTunedLinearFilterLiesInItsBand) {
  std::vector<double> all;
  const std::vector<double> anees = linear_campaign(100, 200, 0.04, 0.04, all);
  const NeesConsistency c = nees_consistency(anees, all, 3, 100);
  EXPECT_NEAR(c.mean, 3.0, 0.1);
  EXPECT_NEAR(c.median, c.chi2_median, 0.1);
  EXPECT_GE(c.fraction_in_band, 0.9) << "95% band: about 95% of the steps inside";
  EXPECT_LE(c.fraction_above_band, 0.06);
}

TEST(Nees, OverconfidentFilterLeavesItsBand) {
  std::vector<double> all;
  const std::vector<double> anees = linear_campaign(100, 200, 0.04, 0.01, all);  // V understated 4×
  const NeesConsistency c = nees_consistency(anees, all, 3, 100);
  EXPECT_GT(c.mean, 4.0);
  EXPECT_GT(c.fraction_above_band, 0.9);
  std::vector<double> all2;
  const std::vector<double> anees2 = linear_campaign(100, 200, 0.04, 0.16, all2);  // overstated 4×
  EXPECT_GT(nees_consistency(anees2, all2, 3, 100).fraction_below_band, 0.9);
}

}  // namespace
}  // namespace relsafe
