// Mirror twin in double (core/mirror_twin.hpp): existence per layout, named cases, ranges, Jacobian.
// The exact-arithmetic check of the same formulas is twin_exact_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "relsafe/core/mirror_twin.hpp"
#include "relsafe/core/random.hpp"

namespace relsafe {
namespace {

TagLayout layout_of(std::initializer_list<Vec2> self, std::initializer_list<Vec2> other) {
  TagLayout l;
  l.self.resize(2, static_cast<Eigen::Index>(self.size()));
  l.other.resize(2, static_cast<Eigen::Index>(other.size()));
  Eigen::Index k = 0;
  for (const Vec2& v : self) l.self.col(k++) = v;
  k = 0;
  for (const Vec2& v : other) l.other.col(k++) = v;
  return l;
}
TagLayout thesis_layout() { return layout_of({{0.2, 0.0}, {-0.2, 0.0}}, {{0.2, 0.0}, {-0.2, 0.0}}); }

TEST(TwinStructure, CollinearityDecidesExistence) {
  // Three own tags on the line y = 2x − 0.3 (exact in binary for these values).
  EXPECT_EQ(twin_structure(layout_of({{0.25, 0.2}, {-0.25, -0.8}, {0.5, 0.7}}, {{0.2, 0.0}, {-0.2, 0.0}})).availability,
            TwinAvailability::exists);
  EXPECT_EQ(twin_structure(layout_of({{0.2, 0.0}, {-0.2, 0.0}, {0.0, 0.2}}, {{0.2, 0.0}, {-0.2, 0.0}})).availability,
            TwinAvailability::self_not_collinear);
  EXPECT_EQ(twin_structure(layout_of({{0.2, 0.0}, {-0.2, 0.0}}, {{0.2, 0.0}, {-0.2, 0.0}, {0.0, 0.2}})).availability,
            TwinAvailability::other_not_collinear);
  EXPECT_EQ(twin_structure(layout_of({{0.2, 0.0}}, {{0.2, 0.0}, {-0.2, 0.0}})).availability,
            TwinAvailability::single_tag);
  EXPECT_EQ(twin_structure(layout_of({{0.2, 0.0}, {-0.2, 0.0}}, {{0.0, 0.0}})).availability,
            TwinAvailability::single_tag);
  EXPECT_FALSE(
      mirror_twin(RelState(1.0, 2.0, 0.3), layout_of({{0.2, 0.0}, {-0.2, 0.0}, {0.0, 0.2}}, {{0.2, 0.0}, {-0.2, 0.0}}))
          .has_value());
}

// Thesis layout (tags on the body x axes through the centres): the twin is (p_x, −p_y, −ψ).
TEST(MirrorTwin, ThesisLayoutReflectsAcrossTheOwnXAxis) {
  const TwinStructure ts = twin_structure(thesis_layout());
  const RelState x(-0.1, -6.0, std::numbers::pi);
  const RelState t = mirror_twin(x, ts);
  EXPECT_NEAR(t(0), -0.1, 1e-15);
  EXPECT_NEAR(t(1), 6.0, 1e-15);
  EXPECT_NEAR(std::abs(t(2)), std::numbers::pi, 1e-15);
  EXPECT_NEAR(twin_position_distance(x, ts), 12.0, 1e-12) << "twice the distance, as in docs/scenarios.md";
  const RelState y(1.0, 2.0, 0.7);
  const RelState ty = mirror_twin(y, ts);
  EXPECT_NEAR(ty(0), 1.0, 1e-15);
  EXPECT_NEAR(ty(1), -2.0, 1e-15);
  EXPECT_NEAR(ty(2), -0.7, 1e-15);
}

// All four tags on one line: the twin is the pose itself (the rank-deficient snapshot).
TEST(MirrorTwin, AllTagsCollinearTwinIsThePose) {
  const TwinStructure ts = twin_structure(thesis_layout());
  const RelState x(3.0, 0.0, 0.0);
  EXPECT_LT((mirror_twin(x, ts) - x).norm(), 1e-15);
  EXPECT_EQ(twin_position_distance(x, ts), 0.0);
  EXPECT_FALSE(in_wrong_basin(Vec2(3.0, 0.1), x, ts));
}

TEST(MirrorTwin, RandomLayoutsRangesAgreeAndTwinIsAnInvolution) {
  Rng rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    auto pt = [&] { return Vec2(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)); };
    const Vec2 a = pt(), b = pt(), c = pt(), d = pt();
    const TagLayout l = layout_of({a, b}, {c, d});
    const TwinStructure ts = twin_structure(l);
    ASSERT_TRUE(ts.exists());
    const RelState x(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-3.1, 3.1));
    const RelState t = mirror_twin(x, ts);
    const RangeVector dx = ranges(x, l), dt = ranges(t, l);
    ASSERT_LT((dx - dt).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + x.head<2>().norm()));
    const RelState back = mirror_twin(t, ts);
    ASSERT_LT((back.head<2>() - x.head<2>()).norm(), 1e-12 * (1.0 + x.head<2>().norm()));
    ASSERT_LT(std::abs(wrap_angle(back(2) - x(2))), 1e-12);
  }
}

// Any number of tags (up to kMaxTags per robot): collinear layouts — on lines of any direction, off the
// body origin — have the twin, with every range the same; a polygon on either robot has none.
TEST(MirrorTwin, ManyCollinearTagsHaveTheTwinPolygonsHaveNone) {
  Rng rng(17);
  auto line_tags = [&](int n) {
    const Vec2 a(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
    const double th = rng.uniform(-3.1, 3.1);
    const Vec2 u(std::cos(th), std::sin(th));
    TagMatrix t(2, n);
    for (int k = 0; k < n; ++k) t.col(k) = a + (-0.3 + 0.6 * k / (n - 1)) * u;  // distinct, on a + s u
    return t;
  };
  TagMatrix hexagon(2, 6);
  for (int k = 0; k < 6; ++k)
    hexagon.col(k) = 0.16 * Vec2(std::cos(k * std::numbers::pi / 3), std::sin(k * std::numbers::pi / 3));
  for (int trial = 0; trial < 500; ++trial) {
    const int ns = 2 + trial % (kMaxTags - 1), no = 2 + (trial / 7) % (kMaxTags - 1);
    const TagLayout l{line_tags(ns), line_tags(no)};
    const TwinStructure ts = twin_structure(l);
    ASSERT_TRUE(ts.exists()) << ns << " + " << no << " collinear tags";
    const RelState x(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-3.1, 3.1));
    const RangeVector dx = ranges(x, l), dt = ranges(mirror_twin(x, ts), l);
    ASSERT_EQ(dx.size(), ns * no);
    ASSERT_LT((dx - dt).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + x.head<2>().norm()));
    EXPECT_EQ(twin_structure(TagLayout{hexagon, l.other}).availability, TwinAvailability::self_not_collinear);
    EXPECT_EQ(twin_structure(TagLayout{l.self, hexagon}).availability, TwinAvailability::other_not_collinear);
  }
  EXPECT_FALSE(twin_structure(TagLayout{hexagon, hexagon}).exists());
}

TEST(MirrorTwin, JacobianMatchesFiniteDifferences) {
  Rng rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    auto pt = [&] { return Vec2(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)); };
    const TagLayout l = layout_of({pt(), pt()}, {pt(), pt()});
    const TwinStructure ts = twin_structure(l);
    const RelState x(rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-3, 3));
    const Mat3 J = J_mirror_twin_x(x, ts);
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      RelState xp = x, xm = x;
      xp(j) += h;
      xm(j) -= h;
      RelState diff = mirror_twin(xp, ts) - mirror_twin(xm, ts);
      diff(2) = wrap_angle(diff(2));
      const Vec3 fd = diff / (2 * h);
      ASSERT_LT((fd - J.col(j)).cwiseAbs().maxCoeff(), 1e-7) << "column " << j;
    }
  }
}

TEST(MirrorTwin, WrongBasinMeansNearerTheTwin) {
  const TwinStructure ts = twin_structure(thesis_layout());
  const RelState truth(0.0, -3.0, std::numbers::pi);
  EXPECT_FALSE(in_wrong_basin(Vec2(0.0, -3.0), truth, ts));
  EXPECT_FALSE(in_wrong_basin(Vec2(2.0, -0.1), truth, ts));
  EXPECT_TRUE(in_wrong_basin(Vec2(0.0, 2.5), truth, ts));
  EXPECT_TRUE(in_wrong_basin(Vec2(-2.0, 0.1), truth, ts));
  EXPECT_FALSE(in_wrong_basin(Vec2(1.0, 0.0), truth, ts)) << "on the mirror line: equidistant, not wrong";
  const TagLayout none = layout_of({{0.2, 0.0}, {-0.2, 0.0}, {0.0, 0.2}}, {{0.2, 0.0}, {-0.2, 0.0}});
  EXPECT_FALSE(in_wrong_basin(Vec2(0.0, 3.0), truth, twin_structure(none)));
}

}  // namespace
}  // namespace relsafe
