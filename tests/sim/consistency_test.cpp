// NEES statistics and their χ² band (relsafe/sim/consistency.hpp): a well-tuned linear Kalman filter
// whose NEES must lie in its band, and a mis-tuned one that must not.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "relsafe/sim/consistency.hpp"
#include "relsafe/core/random.hpp"

namespace relsafe {
namespace {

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

NeesConsistency consistency_of(const std::vector<double>& anees, std::vector<double> all) {
  RunningStats stats;
  for (double x : all) stats.add(x);
  return nees_consistency(anees, stats.mean(), quantile(all, 0.5), 3, 100);
}

TEST(Nees, WellTunedLinearFilterLiesInItsBand) {
  std::vector<double> all;
  const std::vector<double> anees = linear_campaign(100, 200, 0.04, 0.04, all);
  const NeesConsistency c = consistency_of(anees, all);
  EXPECT_NEAR(c.mean, 3.0, 0.1);
  EXPECT_NEAR(c.median, c.chi2_median, 0.1);
  EXPECT_GE(c.fraction_in_band, 0.9) << "95% band: about 95% of the steps inside";
  EXPECT_LE(c.fraction_above_band, 0.06);
}

TEST(Nees, OverconfidentFilterLeavesItsBand) {
  std::vector<double> all;
  const std::vector<double> anees = linear_campaign(100, 200, 0.04, 0.01, all);  // V understated 4×
  const NeesConsistency c = consistency_of(anees, all);
  EXPECT_GT(c.mean, 4.0);
  EXPECT_GT(c.fraction_above_band, 0.9);
  std::vector<double> all2;
  const std::vector<double> anees2 = linear_campaign(100, 200, 0.04, 0.16, all2);  // overstated 4×
  EXPECT_GT(consistency_of(anees2, all2).fraction_below_band, 0.9);
}

}  // namespace
}  // namespace relsafe
