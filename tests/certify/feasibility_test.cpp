// QP feasibility (certify/feasibility.hpp): the margin formula agrees with the core's exact QP, the
// infeasible radii match closed forms, the radii-only scan gives the full grid's radii, and the interval proof
// agrees with the radii.
#include "relsafe/certify/feasibility.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "relsafe/core/random.hpp"
#include "relsafe/core/safety_qp.hpp"
#include "relsafe/testing/bundled.hpp"

namespace relsafe::certify {
namespace {

using relsafe::testing::bundled;

TEST(Feasibility, MarginSignIsTheQpSolversFeasibility) {
  const ParameterSet ps = bundled("thesis-4.4");
  Rng rng(5);
  for (Family f : feasibility_families()) {
    const ConditionParams<double> c = family_constants(f, ps, 1);
    int infeasible = 0;
    for (int i = 0; i < 4000; ++i) {
      const Vec2 p_hat(rng.uniform(-2, 2), rng.uniform(-2, 2));
      const double phi = qp_feasibility_margin<double>(f, p_hat, c, ps.limits.v);
      if (std::abs(phi) < 1e-9) continue;
      const HalfPlane<double> h = family_halfplane(f, p_hat, c);
      const auto qp = solve_box_halfplane_qp<2>(Vec2(0.3, -0.2), h.a, h.b, ps.limits.v.lo, ps.limits.v.hi);
      ASSERT_EQ(qp.feasible, phi >= 0) << family_name(f) << " at " << p_hat.transpose();
      infeasible += phi < 0;
    }
    EXPECT_GT(infeasible, 0) << family_name(f);  // near the origin every family is infeasible
  }
}

TEST(Feasibility, Corollary1RadiiHaveClosedForms) {
  // cor1 on thesis-4.4 (wα = 1/4, R = 1/2, box half-width 1/2): φ(r) = r²/4 − 1/4 + r·σ with σ the
  // box's support, 1/2 on an axis (worst) and √2/2 on a diagonal (best): r = −2σ + √(4σ² + 1).
  const FeasibilityRegion r = analyze_qp_feasibility(Family::cor1, bundled("thesis-4.4"), 1);
  EXPECT_NEAR(r.infeasible_radius_worst, -1.0 + std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(r.infeasible_radius_best, -std::sqrt(2.0) + std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(std::fmod(r.worst_direction_deg, 90.0), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.two_R, 1.0);
}

/// Both outputs of analyze_qp_feasibility: the same radii and directions, bit for bit, and the radii-only scan
/// evaluates fewer samples (its profile is empty).
void expect_same_radii(Family f, const ParameterSet& ps, int robot, int directions, int radii) {
  const FeasibilityRegion full = analyze_qp_feasibility(f, ps, robot, directions, radii);
  const FeasibilityRegion fast = analyze_qp_feasibility(f, ps, robot, directions, radii, FeasibilityOutput::radii);
  SCOPED_TRACE(std::string(family_name(f)) + " robot " + std::to_string(robot));
  EXPECT_EQ(full.profile.size(), static_cast<std::size_t>(radii + 1));
  EXPECT_TRUE(fast.profile.empty());
  EXPECT_EQ(fast.infeasible_radius_worst, full.infeasible_radius_worst);
  EXPECT_EQ(fast.worst_direction_deg, full.worst_direction_deg);
  EXPECT_EQ(fast.infeasible_radius_best, full.infeasible_radius_best);
  EXPECT_EQ(fast.best_direction_deg, full.best_direction_deg);
}

TEST(Feasibility, RadiiOnlyScanGivesTheFullGridsRadii) {
  for (const char* name : {"thesis-4.4", "thesis-5.2", "thesis-remark3", "example1", "hexagon-6"}) {
    SCOPED_TRACE(name);
    const ParameterSet ps = bundled(name);
    for (Family f : feasibility_families())
      for (int robot : {1, 2}) expect_same_radii(f, ps, robot, 180, 400);
  }
  // Random constants and input boxes, some not containing 0 (the support of −u can then be negative along a
  // ray), so that the infeasible radii land anywhere on the grid, also at its ends.
  Rng rng(17);
  int with_radius = 0;
  for (int k = 0; k < 40; ++k) {
    ParameterSet ps = bundled("thesis-4.4");
    ps.R = rng.uniform(0.05, 1.5);
    ps.alpha = rng.uniform(0.05, 3.0);
    ps.gamma = {rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0)};
    ps.kb = rng.uniform(0.1, 3.0);
    ps.rho_max = rng.uniform(1.0, 12.0);
    const double cx = k % 4 == 0 ? rng.uniform(-0.6, 0.6) : 0.0, cy = k % 4 == 0 ? rng.uniform(-0.6, 0.6) : 0.0;
    const double hx = rng.uniform(0.05, 1.0), hy = rng.uniform(0.05, 1.0);
    ps.limits.v = VelocityBox{Vec2(cx - hx, cy - hy), Vec2(cx + hx, cy + hy)};
    SCOPED_TRACE("random set " + std::to_string(k));
    for (Family f : feasibility_families()) {
      expect_same_radii(f, ps, 1, 72, 200);
      with_radius += analyze_qp_feasibility(f, ps, 1, 72, 200, FeasibilityOutput::radii).infeasible_radius_worst > 0;
    }
  }
  EXPECT_GT(with_radius, 40);  // the sets exercise the infeasible part of the grid, not only its feasible one
}

TEST(Feasibility, ProofAgreesWithTheRadii) {
  const ParameterSet ps = bundled("thesis-4.4");
  for (Family f : feasibility_families()) {
    const FeasibilityRegion region = analyze_qp_feasibility(f, ps, 1);
    const ProverResult r = prove_qp_feasible(f, ps, 1);
    SCOPED_TRACE(std::string(family_name(f)));
    if (region.infeasible_radius_worst < region.two_R - 1e-6) {
      EXPECT_EQ(r.status, ProofStatus::proved);
    } else if (region.infeasible_radius_worst > region.two_R + 1e-6) {
      ASSERT_EQ(r.status, ProofStatus::falsified);
      ASSERT_TRUE(r.exact.has_value());
      EXPECT_TRUE(r.exact->counterexample());
      const double x = verify::approximations(r.witness)[0], y = verify::approximations(r.witness)[1];
      EXPECT_GE(std::hypot(x, y), region.two_R - 1e-12);
      EXPECT_LT(qp_feasibility_margin<double>(f, Vec2(x, y), family_constants(f, ps, 1), ps.limits.v), 0.0);
    }
  }
}

}  // namespace
}  // namespace relsafe::certify
