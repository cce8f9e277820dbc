// range_model.hpp: the range model (3.6)-(3.7), its ordering, and the measurement Jacobian (4.28) against
// central finite differences, for 1 to kMaxTags tags on each robot.
#include "relsafe/core/range_model.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <numbers>

#include "relsafe/testing/checkers.hpp"
#include "relsafe/testing/generators.hpp"

namespace {
using namespace relsafe;
using relsafe::testing::central_difference_jacobian;
using relsafe::testing::matrices_close;
namespace gen = relsafe::testing;
using relsafe::testing::kPi;

Eigen::MatrixXd range_fd(const RelState& x, const TagLayout& layout, double h) {
  return central_difference_jacobian([&](const RelState& s) { return Eigen::VectorXd(ranges(s, layout)); }, x, h);
}

TEST(Ranges, ThesisLayoutHeadOnOrderAndValues) {
  // Example 1 geometry: robot 2 one metre ahead of robot 1, facing it (ψ_12 = π). Tags at (±0.2, 0) on both.
  // Robot 2's tag 3 (+0.2 in its frame) sits at x = 0.8 and tag 4 at x = 1.2 in frame 1; robot 1's tags at ±0.2.
  const TagLayout layout = gen::thesis_tag_layout();
  const RangeVector d = ranges(RelState(1.0, 0.0, kPi), layout);
  ASSERT_EQ(d.size(), 4);
  EXPECT_NEAR(d(0), 0.6, 1e-15);  // d^13
  EXPECT_NEAR(d(1), 1.0, 1e-15);  // d^23
  EXPECT_NEAR(d(2), 1.0, 1e-15);  // d^14
  EXPECT_NEAR(d(3), 1.4, 1e-15);  // d^24
  EXPECT_EQ(layout.range_index(1, 0), 1);
  EXPECT_EQ(layout.range_index(0, 1), 2);
}

TEST(RangeJacobian, CollinearTagsLoseRank) {
  // All four tags on one line: every lever arm is along x, so H has zero y and ψ columns (rank 1).
  const TagLayout layout = gen::thesis_tag_layout();
  const RangeJacobian H = relative_range_jacobian(RelState(1.0, 0.0, kPi), layout);
  ASSERT_EQ(H.rows(), 4);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(std::abs(H(k, 0)), 1.0, 1e-15);
    EXPECT_NEAR(H(k, 1), 0.0, 1e-15);
    EXPECT_NEAR(H(k, 2), 0.0, 1e-15);
  }
}

TEST(RangeJacobian, ThesisFormulaByHand) {
  // One pair, robot 2 at p = (1, 1) with ψ = π/2 and its tag at r_m = (0.5, 0); own tag at the origin.
  // Lever = p + R(π/2) r_m = (1, 1.5); u = lever / ‖lever‖; ψ entry = uᵀ R(π/2) [1]× r_m = uᵀ (−0.5, 0).
  TagMatrix own(2, 1), other(2, 1);
  own << 0.0, 0.0;
  other << 0.5, 0.0;
  const RangeJacobian H = relative_range_jacobian(RelState(1.0, 1.0, kPi / 2), TagLayout{own, other});
  const double len = std::sqrt(1.0 + 2.25);
  EXPECT_NEAR(H(0, 0), 1.0 / len, 1e-15);
  EXPECT_NEAR(H(0, 1), 1.5 / len, 1e-15);
  EXPECT_NEAR(H(0, 2), -0.5 / len, 1e-15);
}

RC_GTEST_PROP(RangeJacobian, MatchesFiniteDifferencesThesisLayoutCounts, ()) {
  const RelState x = *gen::relative_state(5.0);
  const TagLayout layout = *gen::tag_layout(2, 2);
  const RangeVector d = ranges(x, layout);
  RC_PRE(d.minCoeff() > 0.02);  // the Jacobian is smooth away from a zero range; small ranges are a named case
  RELSAFE_RC_CHECK(matrices_close(relative_range_jacobian(x, layout), range_fd(x, layout, 1e-6), 1e-6));
}

RC_GTEST_PROP(RangeJacobian, MatchesFiniteDifferencesAnyTagCounts, ()) {
  const RelState x = *gen::relative_state(5.0);
  const TagLayout layout = *gen::tag_layout_any_count();
  RC_TAG(layout.self.cols(), layout.other.cols());
  const RangeVector d = ranges(x, layout);
  RC_ASSERT(d.size() == layout.self.cols() * layout.other.cols());
  RC_PRE(d.minCoeff() > 0.02);
  const RangeJacobian H = relative_range_jacobian(x, layout);
  RC_ASSERT(H.rows() == d.size());
  RELSAFE_RC_CHECK(matrices_close(H, range_fd(x, layout, 1e-6), 1e-6));
  // each position gradient is a unit vector (the direction of the lever arm)
  for (Eigen::Index k = 0; k < H.rows(); ++k) RC_ASSERT(std::abs(H.row(k).head<2>().norm() - 1.0) < 1e-12);
}

TEST(RangeJacobian, NamedEdgeCases) {
  const TagLayout layout = gen::thesis_tag_layout();
  // heading exactly π, off the collinear line
  for (const RelState& x : {RelState(2.0, 0.7, kPi), RelState(-1.0, -1.5, kPi), RelState(0.5, 2.0, -kPi / 2)})
    EXPECT_TRUE(matrices_close(relative_range_jacobian(x, layout), range_fd(x, layout, 1e-6), 1e-6)) << x.transpose();
  // position near a tag: d^13 = 1e-3. Put robot 2's tag 3 just off robot 1's tag 1 (ψ = 0.3).
  // The range's curvature is ~1/d, so the difference step is scaled to the range (1e-3 · d).
  for (const double small : {1e-2, 1e-3}) {
    const double psi = 0.3;
    const Vec2 target = layout.self.col(0) + Vec2(small * std::cos(1.1), small * std::sin(1.1));
    const Vec2 p = target - rotation(psi) * layout.other.col(0);
    const RelState x(p(0), p(1), psi);
    ASSERT_NEAR(ranges(x, layout)(0), small, 1e-15);
    EXPECT_TRUE(matrices_close(relative_range_jacobian(x, layout), range_fd(x, layout, 1e-3 * small), 1e-6))
        << "range " << small;
  }
}

TEST(RangeJacobian, ZeroRangeGivesZeroRowNotNaN) {
  const TagLayout layout = gen::thesis_tag_layout();
  // tag 3 of robot 2 exactly on tag 1 of robot 1 (ψ = 0): p + r_3 − r_1 = 0 ⇒ p = 0.
  const RelState x(0.0, 0.0, 0.0);
  EXPECT_EQ(ranges(x, layout)(0), 0.0);
  const RangeJacobian H = relative_range_jacobian(x, layout);
  EXPECT_TRUE(H.allFinite());
  EXPECT_EQ(H.row(0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(H.row(3).cwiseAbs().maxCoeff(), 0.0);  // d^24 also vanishes there
  EXPECT_GT(H.row(1).norm(), 0.5);
}

RC_GTEST_PROP(Ranges, SwappedLayoutGivesTheSameRangesFromTheOtherRobot, ()) {
  const Pose2 a = *gen::pose(5.0), b = *gen::pose(5.0);
  const TagLayout layout = *gen::tag_layout_any_count();
  const RangeVector d12 = ranges(relative_state(a, b), layout);
  const TagLayout sw = layout.swapped();
  const RangeVector d21 = ranges(relative_state(b, a), sw);
  for (int m = 0; m < layout.other.cols(); ++m)
    for (int n = 0; n < layout.self.cols(); ++n)
      RC_ASSERT(std::abs(d12(layout.range_index(n, m)) - d21(sw.range_index(m, n))) < 1e-12);
}

RC_GTEST_PROP(Ranges, TagRangeIsTheNormOfTheTagOffset, ()) {
  const RelState x = *gen::relative_state(5.0);
  const Vec2 rn = *gen::position_in_disk(0.5), rm = *gen::position_in_disk(0.5);
  const Vec2 off = tag_offset<double>(x.head<2>(), x(2), rn, rm);
  RC_ASSERT((off - (x.head<2>() + rotation(x(2)) * rm - rn)).cwiseAbs().maxCoeff() < 1e-15);
  RC_ASSERT(std::abs(tag_range<double>(x.head<2>(), x(2), rn, rm) - off.norm()) < 1e-15);
}

}  // namespace
