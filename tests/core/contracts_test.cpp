// contracts.hpp: RELSAFE_DEMAND throws whatever the build; RELSAFE_ASSERT aborts where it is armed (the Debug and
// CI builds; elsewhere it is compiled out and its test is not built), at the entry points that carry it.
#include "relsafe/core/contracts.hpp"

#include <gtest/gtest.h>

#include <string>

#include "relsafe/core/safety_qp.hpp"
#include "relsafe/core/unicycle.hpp"

namespace {

int demands_positive(int x) {
  RELSAFE_DEMAND(x > 0, "x must be > 0");
  return x;
}

TEST(Contracts, DemandThrowsNamingTheFunction) {
  EXPECT_EQ(demands_positive(3), 3);
  try {
    demands_positive(-1);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "demands_positive: x must be > 0");
  }
}

#if RELSAFE_ASSERT_IS_ARMED
TEST(ContractsDeathTest, AssertAbortsWithTheConditionWhenArmed) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const Eigen::Vector2d lo(1.0, 0.0), hi(0.0, 1.0);  // not a box: lo(0) > hi(0)
  EXPECT_DEATH(relsafe::solve_box_halfplane_qp<2>(Eigen::Vector2d::Zero(), Eigen::Vector2d(1.0, 0.0), 0.0, lo, hi),
               "assertion failed: \\(lo.array\\(\\) <= hi.array\\(\\)\\).all\\(\\)");
  EXPECT_DEATH(relsafe::body_si_to_uni(relsafe::Vec2(0.1, 0.1), 0.0), "assertion failed: l > 0.0");
}
#endif

}  // namespace
