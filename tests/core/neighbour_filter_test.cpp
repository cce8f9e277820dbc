// The multi-neighbour safety filter (safety_filter.hpp, filter_velocity_neighbours): one half-plane per
// neighbour below the activation range, each the family's at that estimate with this robot's share, one
// exact QP; the two-robot filter as its one-neighbour case; pairwise shares summing to Theorem 4.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <vector>

#include "relsafe/core/conditions.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/testing/generators.hpp"

namespace {
using namespace relsafe;
namespace gen = relsafe::testing;

rc::Gen<Family> decentralized_family() {
  return rc::gen::element(Family::cor1, Family::prop1, Family::prop2, Family::thm5, Family::thm6, Family::thm5_decay);
}

FilterConfig random_config() {
  FilterConfig cfg;
  cfg.family = *decentralized_family();
  cfg.params = *gen::condition_params();
  cfg.box = *gen::velocity_box(1.0);
  cfg.activation_range = *gen::real_in(0.5, 4.0);
  cfg.moments_from_estimator = *rc::gen::arbitrary<bool>();
  return cfg;
}

std::vector<NeighbourEstimate> random_neighbours(const FilterConfig& cfg, int n) {
  std::vector<NeighbourEstimate> out;
  for (int j = 0; j < n; ++j) {
    NeighbourEstimate e;
    e.p_hat = *gen::position_in_annulus(0.2, 4.0);
    e.P_pp = *gen::real_in(0.0, 0.05) * Mat2::Identity();
    e.share = *gen::real_in(0.05, 0.95);
    e.min_range = cfg.activation_range * *gen::real_in(0.0, 2.0);  // about half of them active
    out.push_back(e);
  }
  return out;
}

RC_GTEST_PROP(NeighbourFilter, ActiveNeighboursAreTheFamilyHalfPlanesInOneQp, ()) {
  const FilterConfig cfg = random_config();
  const std::vector<NeighbourEstimate> nb = random_neighbours(cfg, *gen::uniform_index(12));
  const Vec2 v_ref = *gen::position_in_disk(1.5);
  std::vector<HalfPlane<double>> all(nb.size());
  const NeighbourFilterOutput out = filter_velocity_neighbours(cfg, v_ref, nb, all);
  // The enforced set: exactly the neighbours below the activation range, each with its own share and moments.
  std::vector<HalfPlane<double>> enforced;
  for (std::size_t j = 0; j < nb.size(); ++j) {
    ConditionParams<double> c = cfg.params;
    c.w = nb[j].share;
    if (cfg.family == Family::thm6 && cfg.moments_from_estimator) {
      const ErrorMoments m = moments_from_covariance(nb[j].P_pp);
      c.m1 = m.m1;
      c.m2 = m.m2;
    }
    const HalfPlane<double> hp = family_halfplane<double>(cfg.family, nb[j].p_hat, c);
    RC_ASSERT(all[j].a == hp.a);
    RC_ASSERT(all[j].b == hp.b);
    if (nb[j].min_range < cfg.activation_range) enforced.push_back(hp);
  }
  RC_TAG(enforced.size() > 1 ? "several" : (enforced.size() == 1 ? "one" : "none"));
  RC_ASSERT(out.enforced == static_cast<int>(enforced.size()));
  RC_ASSERT(out.active == !enforced.empty());
  RC_ASSERT(out.v.allFinite());
  RC_ASSERT(cfg.box.contains(out.v));
  if (enforced.empty()) {
    RC_ASSERT(out.v == cfg.box.clip(v_ref));
    RC_ASSERT(out.feasible);
    return;
  }
  double worst = -1e300;
  for (const HalfPlane<double>& h : enforced) worst = std::max(worst, -h.slack(out.v));
  RC_ASSERT(out.constraint_value == worst);
  if (enforced.size() == 1) {
    const QpResult<2> q = solve_box_halfplane_qp<2>(v_ref, enforced[0].a, enforced[0].b, cfg.box.lo, cfg.box.hi);
    RC_ASSERT(out.v == q.v);
    RC_ASSERT(out.feasible == q.feasible);
  } else {
    const MultiQpResult q = solve_box_halfplanes_qp(v_ref, enforced, cfg.box.lo, cfg.box.hi);
    RC_ASSERT(out.v == q.v);
    RC_ASSERT(out.status == q.status);
    RC_ASSERT(out.least_violation == q.least_violation);
  }
  RC_ASSERT(out.feasible == (out.status == QpStatus::optimal));
  if (out.feasible) {
    for (const HalfPlane<double>& h : enforced)
      RC_ASSERT(h.slack(out.v) >= -1e-12 * (1.0 + h.a.norm() + std::abs(h.b)));
  } else {
    RC_ASSERT(out.constraint_value > 0.0);
  }
}

RC_GTEST_PROP(NeighbourFilter, OneNeighbourIsTheTwoRobotFilterBitForBit, ()) {
  FilterConfig cfg = random_config();
  const Vec2 v_ref = *gen::position_in_disk(1.5), p = *gen::position_in_disk(4.0);
  const Mat2 P = *gen::real_in(0.0, 0.05) * Mat2::Identity();
  const double range = cfg.activation_range * *gen::real_in(0.0, 1.5);
  const NeighbourEstimate n{p, P, cfg.params.w, range};
  const FilterOutput a = filter_velocity(cfg, v_ref, p, range, P);
  const NeighbourFilterOutput b = filter_velocity_neighbours(cfg, v_ref, std::span(&n, 1));
  RC_ASSERT(a.v == b.v);
  RC_ASSERT(a.active == b.active);
  RC_ASSERT(a.feasible == b.feasible);
  if (a.active) RC_ASSERT(a.constraint_value == b.constraint_value);
}

// w_ij + w_ji = 1 at the true relative positions: the two robots' Cor 1 half-planes add up to Theorem 4's
// centralized condition (4.3) for the pair, so whenever both filters are feasible the pair's barrier obeys it.
RC_GTEST_PROP(NeighbourFilter, PairSharesAddUpToTheCentralizedCondition, ()) {
  FilterConfig cfg;
  cfg.family = Family::cor1;
  cfg.params = *gen::condition_params();
  cfg.box = *gen::velocity_box(1.0);
  cfg.activation_range = 10.0;
  const int n = 2 + *gen::uniform_index(6);
  std::vector<Pose2> x;
  for (int i = 0; i < n; ++i) x.push_back(*gen::pose(3.0));
  std::vector<double> share(static_cast<std::size_t>(n * n));
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      share[static_cast<std::size_t>(i * n + j)] = *gen::real_in(0.05, 0.95);
      share[static_cast<std::size_t>(j * n + i)] = 1.0 - share[static_cast<std::size_t>(i * n + j)];
    }
  std::vector<Vec2> v(static_cast<std::size_t>(n));  // filtered body-frame velocities
  std::vector<bool> ok(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    std::vector<NeighbourEstimate> nb;
    for (int j = 0; j < n; ++j)
      if (j != i) {
        const Vec2 p_ij = rotation(x[static_cast<std::size_t>(i)].psi).transpose() *
                          (x[static_cast<std::size_t>(j)].p - x[static_cast<std::size_t>(i)].p);
        nb.push_back({p_ij, Mat2::Zero(), share[static_cast<std::size_t>(i * n + j)], p_ij.norm()});
      }
    const NeighbourFilterOutput o = filter_velocity_neighbours(cfg, *gen::position_in_disk(1.0), nb);
    v[static_cast<std::size_t>(i)] = o.v;
    ok[static_cast<std::size_t>(i)] = o.feasible;
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (!ok[static_cast<std::size_t>(i)] || !ok[static_cast<std::size_t>(j)]) continue;
      const Pose2 &xi = x[static_cast<std::size_t>(i)], &xj = x[static_cast<std::size_t>(j)];
      const Vec2 p_ij = rotation(xi.psi).transpose() * (xj.p - xi.p),
                 p_ji = rotation(xj.psi).transpose() * (xi.p - xj.p);
      const HalfPlane4<double> c = centralized_halfplane<double>(p_ij, p_ji, cfg.params.R, cfg.params.alpha);
      Eigen::Vector4d vv;
      vv << v[static_cast<std::size_t>(i)], v[static_cast<std::size_t>(j)];
      RC_ASSERT(c.a.dot(vv) <= c.b + 1e-9 * (1.0 + std::abs(c.b)));
    }
}

TEST(NeighbourFilter, NoneEnforcedClipsAndCoincidentRobotsAreNoNaN) {
  FilterConfig cfg;  // cor1, activation 2 m
  cfg.params = ConditionParams<double>{0.5, 0.5, 0.5, 0.3, 0.7072, 0.5, 0.1, 0.0, 16.0, 0.125, 0.02};
  const std::vector<NeighbourEstimate> far{{Vec2(3.0, 0.0), Mat2::Zero(), 0.5, 3.0},
                                           {Vec2(0.0, 5.0), Mat2::Zero(), 0.5, 5.0}};
  const NeighbourFilterOutput a = filter_velocity_neighbours(cfg, Vec2(2.0, 0.1), far);
  EXPECT_FALSE(a.active);
  EXPECT_EQ(a.v, Vec2(0.5, 0.1));
  EXPECT_EQ(a.constraint_value, 0.0);
  // Two neighbours, one at p̂ = 0 (a zero row with b = −wα4R² < 0): infeasible, never a NaN.
  const std::vector<NeighbourEstimate> bad{{Vec2::Zero(), Mat2::Zero(), 0.5, 0.0},
                                           {Vec2(1.5, 0.0), Mat2::Zero(), 0.5, 1.5}};
  const NeighbourFilterOutput b = filter_velocity_neighbours(cfg, Vec2(0.4, 0.0), bad);
  EXPECT_TRUE(b.v.allFinite());
  EXPECT_FALSE(b.feasible);
  EXPECT_EQ(b.status, QpStatus::infeasible);
  EXPECT_LE(Vec2(1.5, 0.0).dot(b.v), 0.25 * (2.25 - 1.0) + 1e-15) << "the other neighbour is still enforced";
}

TEST(NeighbourFilter, MoreThanTheCapacityIsRefused) {
  FilterConfig cfg;
  cfg.params = ConditionParams<double>{0.5, 0.5, 0.5, 0.3, 0.7072, 0.5, 0.1, 0.0, 16.0, 0.125, 0.02};
  cfg.activation_range = 100.0;
  std::vector<NeighbourEstimate> many;
  for (int j = 0; j <= kMaxQpHalfPlanes; ++j) {
    const double th = 0.1 * j;
    many.push_back({(3.0 + 0.01 * j) * Vec2(std::cos(th), std::sin(th)), Mat2::Zero(), 0.5, 3.0});
  }
  const NeighbourFilterOutput o = filter_velocity_neighbours(cfg, Vec2(0.4, 0.3), many);
  EXPECT_EQ(o.status, QpStatus::over_capacity);
  EXPECT_FALSE(o.feasible);
  EXPECT_EQ(o.enforced, kMaxQpHalfPlanes + 1);
  EXPECT_EQ(o.v, Vec2(0.4, 0.3));
  many.pop_back();
  EXPECT_EQ(filter_velocity_neighbours(cfg, Vec2(0.4, 0.3), many).status, QpStatus::optimal);
}

}  // namespace
