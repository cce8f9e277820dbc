// neighbour_grid.hpp: the grid's neighbour lists (all at once, or robot by robot from the cells) equal
// the O(N²) scan's, sorted, on random swarms,
// on robots placed on cell boundaries and at exactly the range, coincident robots, far-apart clusters.
#include "relsafe/sim/neighbour_grid.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <vector>

#include "relsafe/testing/generators.hpp"

namespace {
using namespace relsafe;
namespace gen = relsafe::testing;

/// The oracle: every pair, with the grid's predicate.
std::vector<std::vector<int>> brute_force(const std::vector<Vec2>& p, double r) {
  std::vector<std::vector<int>> out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j)
      if (i != j && (p[j] - p[i]).squaredNorm() <= r * r) out[i].push_back(static_cast<int>(j));
  return out;
}

::testing::AssertionResult same_as_brute_force(const std::vector<Vec2>& p, double r) {
  NeighbourGrid grid;
  grid.build(p, r);
  const auto expected = brute_force(p, r);
  if (grid.robot_count() != static_cast<int>(p.size())) return ::testing::AssertionFailure() << "robot count";
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::span<const int> got = grid.neighbours(static_cast<int>(i));
    if (!std::equal(got.begin(), got.end(), expected[i].begin(), expected[i].end()))
      return ::testing::AssertionFailure()
             << "robot " << i << ": " << got.size() << " neighbours, expected " << expected[i].size();
    pairs += got.size();
  }
  if (grid.pair_count() * 2 != pairs) return ::testing::AssertionFailure() << "pair count";
  // The same lists robot by robot from the cells alone (bin, then neighbours_of), into a used buffer.
  NeighbourGrid cells;
  cells.bin(p, r);
  std::vector<int> got{-1, -2};
  for (std::size_t i = 0; i < p.size(); ++i) {
    cells.neighbours_of(static_cast<int>(i), got);
    if (got != expected[i]) return ::testing::AssertionFailure() << "robot " << i << ": neighbours_of after bin";
  }
  return ::testing::AssertionSuccess();
}

RC_GTEST_PROP(NeighbourGrid, EqualsTheBruteForceScan, ()) {
  const double r = *gen::real_in(0.1, 3.0);
  const int n = *gen::uniform_index(150);
  const double side = r * *gen::real_in(0.5, 15.0);
  const Vec2 origin(*gen::symmetric_real(100.0), *gen::symmetric_real(100.0));
  std::vector<Vec2> p;
  for (int i = 0; i < n; ++i) {
    const int kind = *gen::uniform_index(8);
    if (kind == 0 && !p.empty()) {  // exactly at the range from an earlier robot, along an axis
      const Vec2& q = p[static_cast<std::size_t>(*gen::uniform_index(static_cast<int>(p.size())))];
      p.push_back(q + Vec2(*rc::gen::element(r, -r), 0.0));
    } else if (kind == 1) {  // on a cell boundary (a multiple of r from the origin)
      p.push_back(origin +
                  r * Vec2(static_cast<double>(*gen::uniform_index(10)), static_cast<double>(*gen::uniform_index(10))));
    } else if (kind == 2 && !p.empty()) {  // coincident with an earlier robot
      p.push_back(p[static_cast<std::size_t>(*gen::uniform_index(static_cast<int>(p.size())))]);
    } else {
      p.push_back(origin + Vec2(*gen::real_in(0.0, side), *gen::real_in(0.0, side)));
    }
  }
  RC_ASSERT(same_as_brute_force(p, r));
}

TEST(NeighbourGrid, NamedConfigurations) {
  EXPECT_TRUE(same_as_brute_force({}, 1.0));
  EXPECT_TRUE(same_as_brute_force({Vec2(0.3, 0.4)}, 1.0));
  EXPECT_TRUE(same_as_brute_force(std::vector<Vec2>(5, Vec2(1.0, -2.0)), 0.5)) << "all coincident";
  // A line at spacing exactly r: 2 neighbours each (1 at the ends), none at 2r.
  std::vector<Vec2> line;
  for (int i = 0; i < 20; ++i) line.push_back(Vec2(0.25 * i, 3.0));
  NeighbourGrid g;
  g.build(line, 0.25);
  EXPECT_EQ(g.neighbours(0).size(), 1u);
  EXPECT_EQ(g.neighbours(7).size(), 2u);
  EXPECT_EQ(g.neighbours(7)[0], 6);
  EXPECT_EQ(g.neighbours(7)[1], 8);
  // (3, 4) apart with r = 5: exactly at the range (25 = 25 in floating point); just beyond: not.
  EXPECT_EQ(same_as_brute_force({Vec2(0, 0), Vec2(3, 4)}, 5.0), ::testing::AssertionSuccess());
  g.build(std::vector<Vec2>{Vec2(0, 0), Vec2(3, 4), Vec2(-3, 4.0000001)}, 5.0);
  EXPECT_EQ(g.neighbours(0).size(), 1u);
  // Two clusters 10⁶ ranges apart: only the pairs within each.
  std::vector<Vec2> clusters;
  for (int i = 0; i < 10; ++i) clusters.push_back(Vec2(0.1 * i, 0.0));
  for (int i = 0; i < 10; ++i) clusters.push_back(Vec2(1e6 + 0.1 * i, 5e5));
  EXPECT_TRUE(same_as_brute_force(clusters, 1.0));
}

TEST(NeighbourGrid, CandidatesGrowWithTheSwarmNotItsSquare) {
  // A lattice at spacing 1.1, range 1.2: the 3 × 3 cells around a robot hold about 9 (1.2/1.1)² robots.
  for (const int side : {10, 40}) {
    std::vector<Vec2> p;
    for (int i = 0; i < side; ++i)
      for (int j = 0; j < side; ++j) p.push_back(Vec2(1.1 * i, 1.1 * j));
    NeighbourGrid g;
    g.build(p, 1.2);
    EXPECT_LE(g.candidate_count(), 12u * p.size()) << side;  // about 9 · (1.2/1.1)² per robot, for any size
    EXPECT_EQ(g.neighbours(side + 1).size(), 4u);            // an interior robot: its 4 lattice neighbours at 1.1
  }
}

TEST(NeighbourGrid, RebuildReusesAndForgets) {
  NeighbourGrid g;
  g.build(std::vector<Vec2>{Vec2(0, 0), Vec2(0.5, 0)}, 1.0);
  EXPECT_EQ(g.pair_count(), 1u);
  g.build(std::vector<Vec2>{Vec2(0, 0), Vec2(5, 0), Vec2(10, 0)}, 1.0);
  EXPECT_EQ(g.pair_count(), 0u);
  EXPECT_EQ(g.robot_count(), 3);
  EXPECT_TRUE(g.neighbours(2).empty());
}

}  // namespace
