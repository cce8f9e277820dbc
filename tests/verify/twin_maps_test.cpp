// Twin maps (verify/twin_maps.hpp): the twin distance of the thesis layout is 2|y|; the separation
// time is finite for motion across the tag line, infinite along it, and independent of the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "relsafe/verify/twin_maps.hpp"

namespace relsafe::verify {
namespace {

TagLayout thesis_layout() {
  TagLayout l;
  l.self.resize(2, 2);
  l.other.resize(2, 2);
  l.self << 0.2, -0.2, 0.0, 0.0;
  l.other << 0.2, -0.2, 0.0, 0.0;
  return l;
}

MapGrid small_twin_grid() {
  MapGrid g;
  g.x = {-4.0, 4.0, 17};
  g.y = {-4.0, 4.0, 17};
  g.psi_deg = {0.0, 270.0, 4};
  return g;
}

TEST(TwinMaps, ThesisLayoutTwinDistanceIsTwiceTheLateralOffset) {
  const MapGrid g = small_twin_grid();
  const TwinDistanceMap m = compute_twin_distance_map(thesis_layout(), g, 2);
  ASSERT_TRUE(m.twin.exists());
  for (int s = 0; s < g.psi_deg.n; ++s)
    for (int j = 0; j < g.y.n; ++j)
      for (int i = 0; i < g.x.n; ++i) {
        const std::size_t k = g.index(i, j, s);
        ASSERT_NEAR(m.position_distance[k], 2.0 * std::abs(g.y.at(j)), 1e-12);
        const double psi = g.psi_deg.at(s) * M_PI / 180.0;
        ASSERT_NEAR(m.heading_distance[k], std::abs(std::remainder(2.0 * psi, 2.0 * M_PI)), 1e-12);
      }
  const TwinMapStatistics st = twin_map_statistics(m, nullptr, 1.0, 4.0);
  EXPECT_GT(st.cells, 0u);
  EXPECT_NEAR(st.max_position_distance, 8.0, 1e-12);
}

TEST(TwinMaps, NoTwinNoDistance) {
  TagLayout l = thesis_layout();
  l.other.conservativeResize(2, 3);
  l.other.col(2) = Vec2(0.0, 0.2);
  const TwinDistanceMap m = compute_twin_distance_map(l, small_twin_grid(), 1);
  EXPECT_FALSE(m.twin.exists());
  EXPECT_EQ(*std::max_element(m.position_distance.begin(), m.position_distance.end()), 0.0);
  EXPECT_TRUE(twin_separation_llr(RelState(1, 2, 0), l, 0.1, TwinMotion{}).empty());
}

// Up to 8 tags per robot: eight collinear tags on each body x axis have the thesis layout's twin (2|y|)
// and separate under motion across the line; six on a hexagon have no twin, so no map.
TEST(TwinMaps, ManyTagsCollinearHaveTheTwinHexagonsHaveNone) {
  TagLayout line;
  line.self.resize(2, 8);
  for (int k = 0; k < 8; ++k) line.self.col(k) = Vec2(-0.35 + 0.1 * k, 0.0);
  line.other = line.self;
  const MapGrid g = small_twin_grid();
  const TwinDistanceMap m = compute_twin_distance_map(line, g, 2);
  ASSERT_TRUE(m.twin.exists());
  for (int j = 0; j < g.y.n; ++j) ASSERT_NEAR(m.position_distance[g.index(3, j, 0)], 2.0 * std::abs(g.y.at(j)), 1e-12);
  EXPECT_TRUE(std::isfinite(twin_separation_time(RelState(0.5, -4.0, M_PI), line, 0.083, TwinMotion{})));
  TagLayout hex;
  hex.self.resize(2, 6);
  for (int k = 0; k < 6; ++k) hex.self.col(k) = 0.16 * Vec2(std::cos(k * M_PI / 3), std::sin(k * M_PI / 3));
  hex.other = hex.self;
  const TwinDistanceMap h = compute_twin_distance_map(hex, g, 2);
  EXPECT_FALSE(h.twin.exists());
  EXPECT_EQ(h.twin.availability, TwinAvailability::self_not_collinear);
  EXPECT_EQ(*std::max_element(h.position_distance.begin(), h.position_distance.end()), 0.0);
  const SeparationTimeMap st = compute_separation_time_map(hex, 0.083, g, TwinMotion{}, 2);
  EXPECT_TRUE(std::all_of(st.time.begin(), st.time.end(), [](double t) { return std::isinf(t); }));
}

TEST(TwinMaps, MotionAcrossTheTagLineSeparatesAlongItDoesNot) {
  const TagLayout l = thesis_layout();
  const RelState x(0.5, -4.0, M_PI);
  TwinMotion across;  // default: 0.2 m/s along the own body y axis
  const double t = twin_separation_time(x, l, 0.083, across);
  EXPECT_TRUE(std::isfinite(t));
  EXPECT_GT(t, 0.0) << "at t = 0 the ranges are identical";
  EXPECT_LT(t, 10.0);
  const std::vector<double> D = twin_separation_llr(x, l, 0.083, across);
  for (std::size_t k = 1; k < D.size(); ++k) ASSERT_GE(D[k], D[k - 1]);
  EXPECT_EQ(D.front(), 0.0);
  TwinMotion along;
  along.u_self = Twist2{Vec2(0.2, 0.0), 0.0};
  EXPECT_TRUE(std::isinf(twin_separation_time(x, l, 0.083, along)));
  EXPECT_LT(twin_separation_llr(x, l, 0.083, along).back(), 1e-20);
  TwinMotion turning;
  turning.u_self = Twist2{Vec2::Zero(), 0.1};
  EXPECT_TRUE(std::isfinite(twin_separation_time(x, l, 0.083, turning))) << "rotation flips under the mirror";
  // More noise, later separation.
  EXPECT_GT(twin_separation_time(x, l, 0.5, across), t);
}

TEST(TwinMaps, SeparationMapIsThreadIndependent) {
  const MapGrid g = small_twin_grid();
  const SeparationTimeMap a = compute_separation_time_map(thesis_layout(), 0.083, g, TwinMotion{}, 1);
  const SeparationTimeMap b = compute_separation_time_map(thesis_layout(), 0.083, g, TwinMotion{}, 2);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.llr_at_horizon, b.llr_at_horizon);
  const TwinDistanceMap d = compute_twin_distance_map(thesis_layout(), g, 2);
  const TwinWorstOverHeading w = twin_worst_over_heading(d, &a);
  EXPECT_EQ(w.max_separation_time.size(), 17u * 17u);
  const MapGrid thin = thinned_grid(MapGrid{}, 41);
  EXPECT_EQ(thin.x.n, 41);
  EXPECT_EQ(thin.x.lo, MapGrid{}.x.lo);
  EXPECT_EQ(thin.x.hi, MapGrid{}.x.hi);
}

}  // namespace
}  // namespace relsafe::verify
