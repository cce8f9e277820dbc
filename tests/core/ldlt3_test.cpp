// ldlt3.hpp: the written-out 3 × 3 solve gives the bits of Eigen's LDLT solve — on covariances of every
// conditioning, with every pivot order, on diagonal, singular, indefinite and non-finite matrices.
#include "relsafe/core/ldlt3.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <bit>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "relsafe/core/random.hpp"

namespace {
using namespace relsafe;

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

bool same_bits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return bits(a(0)) == bits(b(0)) && bits(a(1)) == bits(b(1)) && bits(a(2)) == bits(b(2));
}

// L D Lᵀ with random unit-lower L and D spread over `decades` decades, permuted: every pivot order.
Eigen::Matrix3d random_covariance(Rng& rng, double decades) {
  Eigen::Matrix3d L = Eigen::Matrix3d::Identity();
  L(1, 0) = rng.uniform(-2.0, 2.0);
  L(2, 0) = rng.uniform(-2.0, 2.0);
  L(2, 1) = rng.uniform(-2.0, 2.0);
  Eigen::Vector3d d;
  for (int i = 0; i < 3; ++i) d(i) = std::pow(10.0, rng.uniform(-decades, decades));
  Eigen::Matrix3d A = L * d.asDiagonal() * L.transpose();
  A = (0.5 * (A + A.transpose())).eval();  // exactly symmetric, as the EKF keeps P
  Eigen::Vector3i perm(0, 1, 2);
  for (int i = 2; i > 0; --i)
    std::swap(perm(i), perm(static_cast<int>(rng.next_u64() % static_cast<std::uint64_t>(i + 1))));
  Eigen::Matrix3d B;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) B(i, j) = A(perm(i), perm(j));
  return B;
}

TEST(Ldlt3, SameBitsAsEigensLdltOnCovariances) {
  Rng rng(20261217);
  int checked = 0;
  for (const double decades : {0.5, 3.0, 8.0}) {
    for (int n = 0; n < 200000; ++n) {
      const Eigen::Matrix3d A = random_covariance(rng, decades);
      const Eigen::Vector3d b(rng.normal(), rng.normal(), rng.normal());
      const Eigen::Vector3d ref = A.ldlt().solve(b);
      const Eigen::Vector3d x = ldlt_solve3(A, b);
      ASSERT_TRUE(same_bits(x, ref)) << "A =\n"
                                     << A << "\nb = " << b.transpose() << "\nx = " << x.transpose()
                                     << "\nEigen: " << ref.transpose();
      ++checked;
    }
  }
  EXPECT_EQ(checked, 600000);
}

TEST(Ldlt3, SameBitsOnTiesDiagonalSingularIndefiniteAndNonFinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d b(0.3, -1.7, 2.9);
  std::vector<Eigen::Matrix3d> cases;
  Eigen::Matrix3d A;
  A << 2, 1, 0.5, 1, 2, 0.25, 0.5, 0.25, 2;  // equal diagonal: the first of equals pivots
  cases.push_back(A);
  cases.push_back(Eigen::Vector3d(1e-3, 4.0, 0.5).asDiagonal());
  cases.push_back(Eigen::Vector3d(1.0, 0.0, 2.0).asDiagonal());  // singular: a zero pivot
  cases.push_back(Eigen::Matrix3d::Zero());
  A << 1, 2, 0, 2, 1, 0, 0, 0, -3;  // indefinite
  cases.push_back(A);
  A << 1, 0.1, 0.2, 0.1, 1e-310, 0, 0.2, 0, 1;  // a subnormal diagonal entry
  cases.push_back(A);
  A = Eigen::Matrix3d::Identity();
  A(1, 1) = nan;
  cases.push_back(A);
  A(1, 1) = inf;
  cases.push_back(A);
  for (const Eigen::Matrix3d& M : cases) {
    const Eigen::Vector3d ref = M.ldlt().solve(b), x = ldlt_solve3(M, b);
    for (int i = 0; i < 3; ++i) {
      if (std::isnan(ref(i))) EXPECT_TRUE(std::isnan(x(i))) << M;
      else EXPECT_EQ(bits(x(i)), bits(ref(i))) << M << "\n" << x.transpose() << " vs " << ref.transpose();
    }
  }
}

}  // namespace
