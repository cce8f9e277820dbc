// The exact two-variable QP with several half-planes and a box (safety_qp.hpp, solve_box_halfplanes_qp):
// against the one-half-plane solver, against Dykstra's alternating projections (an independent method),
// KKT-free optimality by sampling, and the least-violation answer when the polygon is empty.
#include <gtest/gtest.h>

#include "relsafe/core/random.hpp"
#include "relsafe/core/safety_qp.hpp"

namespace relsafe {
namespace {

using V2 = Eigen::Vector2d;

struct Instance {
  V2 v_ref, lo, hi;
  HalfPlaneSet2 planes;
};

Instance random_instance(Rng& rng, int k) {
  Instance q;
  q.lo = V2(rng.uniform(-1.0, -0.1), rng.uniform(-1.0, -0.1));
  q.hi = V2(rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0));
  q.v_ref = V2(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5));
  for (int i = 0; i < k; ++i) {
    const V2 a(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
    q.planes.add(a, rng.uniform(-1.0, 1.0));
  }
  return q;
}

bool feasible_point(const Instance& q, const V2& v, double tol) {
  if ((v.array() < q.lo.array() - tol).any() || (v.array() > q.hi.array() + tol).any()) return false;
  for (int i = 0; i < q.planes.count; ++i)
    if (q.planes.a[static_cast<std::size_t>(i)].dot(v) - q.planes.b[static_cast<std::size_t>(i)] > tol) return false;
  return true;
}

/// Dykstra's algorithm: the projection of v_ref onto the intersection of the box and the half-planes.
V2 dykstra(const Instance& q, int iters = 20000) {
  const int m = q.planes.count + 1;
  std::vector<V2> inc(static_cast<std::size_t>(m), V2::Zero());
  V2 x = q.v_ref;
  for (int it = 0; it < iters; ++it)
    for (int j = 0; j < m; ++j) {
      const V2 y = x + inc[static_cast<std::size_t>(j)];
      V2 p;
      if (j == q.planes.count) {
        p = y.cwiseMax(q.lo).cwiseMin(q.hi);
      } else {
        const V2& a = q.planes.a[static_cast<std::size_t>(j)];
        const double g = a.dot(y) - q.planes.b[static_cast<std::size_t>(j)];
        p = g > 0.0 ? V2(y - (g / a.squaredNorm()) * a) : y;
      }
      inc[static_cast<std::size_t>(j)] = y - p;
      x = p;
    }
  return x;
}

TEST(MultiHalfPlaneQp, OneHalfPlaneMatchesTheSingleSolver) {
  Rng rng(1);
  for (int trial = 0; trial < 5000; ++trial) {
    const Instance q = random_instance(rng, 1);
    const MultiQpResult m = solve_box_halfplanes_qp(q.v_ref, q.planes, q.lo, q.hi);
    const QpResult<2> s = solve_box_halfplane_qp<2>(q.v_ref, q.planes.a[0], q.planes.b[0], q.lo, q.hi);
    ASSERT_EQ(m.feasible, s.feasible) << "trial " << trial;
    ASSERT_LT((m.v - s.v).norm(), 1e-9) << "trial " << trial << " multi " << m.v.transpose() << " single "
                                        << s.v.transpose();
  }
}

TEST(MultiHalfPlaneQp, FeasibleInstancesMatchDykstraAndAreOptimal) {
  Rng rng(2);
  int feasible = 0, binding_two = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int k = 2 + trial % 5;
    const Instance q = random_instance(rng, k);
    const MultiQpResult m = solve_box_halfplanes_qp(q.v_ref, q.planes, q.lo, q.hi);
    if (!m.feasible) continue;
    ++feasible;
    ASSERT_TRUE(feasible_point(q, m.v, 1e-12)) << "trial " << trial;
    ASSERT_LE(m.violation, 1e-12);
    const V2 d = dykstra(q);
    ASSERT_LT((m.v - d).norm(), 1e-6) << "trial " << trial << " exact " << m.v.transpose() << " dykstra "
                                      << d.transpose();
    // No sampled feasible point is closer to v_ref.
    const double best = (m.v - q.v_ref).squaredNorm();
    for (int s = 0; s < 200; ++s) {
      const V2 v(rng.uniform(q.lo.x(), q.hi.x()), rng.uniform(q.lo.y(), q.hi.y()));
      if (feasible_point(q, v, 0.0)) {
        ASSERT_GE((v - q.v_ref).squaredNorm(), best - 1e-12);
      }
    }
    binding_two += __builtin_popcount(m.active_mask) >= 2 ? 1 : 0;
  }
  EXPECT_GT(feasible, 75);
  EXPECT_GT(binding_two, 5) << "vertex solutions (two active half-planes) must be exercised";
}

TEST(MultiHalfPlaneQp, InfeasibleMinimizesTheLargestViolation) {
  Rng rng(3);
  int infeasible = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const Instance q = random_instance(rng, 2 + trial % 4);
    const MultiQpResult m = solve_box_halfplanes_qp(q.v_ref, q.planes, q.lo, q.hi);
    if (m.feasible) continue;
    ++infeasible;
    ASSERT_GT(m.violation, 0.0);
    ASSERT_TRUE((m.v.array() >= q.lo.array()).all() && (m.v.array() <= q.hi.array()).all());
    // A fine grid never does better than the LP vertex (up to the grid's resolution).
    double grid_best = 1e300;
    for (int i = 0; i <= 100; ++i)
      for (int j = 0; j <= 100; ++j) {
        const V2 v(q.lo.x() + (q.hi.x() - q.lo.x()) * i / 100.0, q.lo.y() + (q.hi.y() - q.lo.y()) * j / 100.0);
        double g = -1e300;
        for (int h = 0; h < q.planes.count; ++h)
          g = std::max(g, q.planes.a[static_cast<std::size_t>(h)].dot(v) - q.planes.b[static_cast<std::size_t>(h)]);
        grid_best = std::min(grid_best, g);
      }
    ASSERT_LE(m.violation, grid_best + 1e-9) << "trial " << trial;  // t* is found to ~1e-12
  }
  EXPECT_GT(infeasible, 50);
}

TEST(MultiHalfPlaneQp, NamedCases) {
  const V2 lo(-0.5, -0.5), hi(0.5, 0.5);
  HalfPlaneSet2 none;
  EXPECT_EQ(solve_box_halfplanes_qp(V2(2.0, -2.0), none, lo, hi).v, V2(0.5, -0.5));
  // A pose and its mirror twin ahead and behind: v_y is squeezed from both sides.
  HalfPlaneSet2 twin;
  twin.add(V2(0.0, -1.5), 0.1);  // −1.5 v_y ≤ 0.1
  twin.add(V2(0.0, 1.5), 0.1);   //  1.5 v_y ≤ 0.1
  const MultiQpResult r = solve_box_halfplanes_qp(V2(0.2, -0.4), twin, lo, hi);
  EXPECT_TRUE(r.feasible);
  EXPECT_NEAR(r.v.x(), 0.2, 1e-15);
  EXPECT_NEAR(r.v.y(), -0.1 / 1.5, 1e-15);
  EXPECT_EQ(r.active_mask, 1u);
  // Zero normals: b ≥ 0 admits all; b < 0 makes the QP infeasible everywhere with violation −b.
  HalfPlaneSet2 z;
  z.add(V2::Zero(), 0.0);
  EXPECT_TRUE(solve_box_halfplanes_qp(V2(0.1, 0.2), z, lo, hi).feasible);
  HalfPlaneSet2 zneg;
  zneg.add(V2::Zero(), -0.25);
  const MultiQpResult rz = solve_box_halfplanes_qp(V2(0.1, 0.2), zneg, lo, hi);
  EXPECT_FALSE(rz.feasible);
  EXPECT_DOUBLE_EQ(rz.violation, 0.25);
  EXPECT_NEAR((rz.v - V2(0.1, 0.2)).norm(), 0.0, 1e-12) << "all inputs violate equally: the nearest is v_ref";
  // The polygon is the single corner (0.5, 0.5).
  HalfPlaneSet2 corner;
  corner.add(V2(-1.0, 0.0), -0.5);
  corner.add(V2(0.0, -1.0), -0.5);
  const MultiQpResult rc = solve_box_halfplanes_qp(V2(-1.0, -1.0), corner, lo, hi);
  EXPECT_TRUE(rc.feasible);
  EXPECT_EQ(rc.v, V2(0.5, 0.5));
  // Full set: a ninth half-plane is refused.
  HalfPlaneSet2 full;
  for (int i = 0; i < kMaxQpHalfPlanes; ++i) EXPECT_TRUE(full.add(V2(1.0, 0.0), 1.0));
  EXPECT_FALSE(full.add(V2(1.0, 0.0), 1.0));
}

}  // namespace
}  // namespace relsafe
