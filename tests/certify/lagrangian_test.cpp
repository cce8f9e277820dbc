// The duality prover (certify/lagrangian.hpp): v eliminated by weak duality. Sound — planted false claims
// are never proved, proofs agree with dense sampling, the dual bound is an upper bound — and strong enough
// to prove the thesis's propositions that the full branch and bound cannot within its budget.
#include "relsafe/certify/lagrangian.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <utility>

#include "relsafe/certify/feasibility.hpp"
#include "relsafe/certify/interval_dual.hpp"
#include "relsafe/certify/reduced_claims.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/testing/bundled.hpp"

namespace relsafe::certify {
namespace {

using verify::ClaimConstants;
using verify::ClaimId;

using relsafe::testing::bundled;

TEST(Duality, DualBoundIsAnUpperBoundOnTheAdmittedMaximum) {
  Rng rng(3);
  const VelocityBox box{Vec2(-0.5, -0.5), Vec2(0.5, 0.5)};
  const double kb = 0.6;  // the ball cuts the box's corners
  for (int trial = 0; trial < 300; ++trial) {
    const Vec2 a_c(rng.uniform(-2, 2), rng.uniform(-2, 2)), a_f(rng.uniform(-2, 2), rng.uniform(-2, 2));
    const double b_f = rng.uniform(-1, 1);
    const double lam = dual_multiplier(a_c, a_f, b_f, box, kb);
    ASSERT_GE(lam, 0.0);
    const Vec2 q = a_c - lam * a_f;
    const double bound = lam * b_f + std::min(box_support<double>(q, box), kb * q.norm());
    for (int s = 0; s < 400; ++s) {
      const Vec2 v(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
      if (v.norm() > kb || a_f.dot(v) > b_f) continue;
      ASSERT_LE(a_c.dot(v), bound + 1e-12);
    }
  }
}

TEST(Duality, DerivativesDoNotDependOnWhichComponentsAreLive) {
  // interval_dual.hpp computes only the live components (those of the coordinates an operand depends on). The
  // same reduced claim with its coordinates placed at components 2..5 must give the same gradient bit for bit,
  // and a coordinate's component stays exactly 0 where it is not live.
  Rng rng(5);
  int reduced = 0;
  for (const char* set : {"thesis-4.4", "hexagon-6"}) {
    const verify::Claim claim = verify::make_claim(ClaimId::prop2_everywhere, bundled(set));
    const auto k = claim.constants.cast<detail::IntervalDual>();
    const VelocityBox box{Vec2(claim.variables[4].lo, claim.variables[5].lo),
                          Vec2(claim.variables[4].hi, claim.variables[5].hi)};
    for (int trial = 0; trial < 50; ++trial) {
      std::array<detail::IntervalDual, 4> low, high;
      RoundingGuard guard;
      for (int i = 0; i < 4; ++i) {
        const auto& var = claim.variables[static_cast<std::size_t>(i)];
        const double a = rng.uniform(var.lo, var.hi), w = 0.05 * (var.hi - var.lo) * rng.uniform(0, 1);
        low[static_cast<std::size_t>(i)] = detail::IntervalDual::variable(Interval(a, a + w), i);
        high[static_cast<std::size_t>(i)] = detail::IntervalDual::variable(Interval(a, a + w), i + 2);
      }
      const double lambda = rng.uniform(0, 2);
      const auto gl = dual_claim(claim.id, claim.options, k, box, lambda, low.data());
      const auto gh = dual_claim(claim.id, claim.options, k, box, lambda, high.data());
      // all 6 where a square root touched 0 (its gradient marked unbounded in full)
      const bool saved = gl.conclusion.lhs.live == 0b1111u;
      reduced += saved ? 1 : 0;
      if (saved) {
        ASSERT_EQ(gh.conclusion.lhs.live, 0b111100u);
      }
      for (const auto& [l, h] :
           {std::pair{gl.conclusion.lhs, gh.conclusion.lhs}, std::pair{gl.conclusion.rhs, gh.conclusion.rhs}}) {
        ASSERT_EQ(l.v.lo(), h.v.lo());
        ASSERT_EQ(l.v.hi(), h.v.hi());
        for (std::size_t j = 0; j < 4; ++j) {
          ASSERT_EQ(l.d[j].lo(), h.d[j + 2].lo()) << set << " component " << j;
          ASSERT_EQ(l.d[j].hi(), h.d[j + 2].hi()) << set << " component " << j;
        }
        if (saved) {
          for (std::size_t j = 0; j < 2; ++j) ASSERT_TRUE(h.d[j].lo() == 0.0 && h.d[j].hi() == 0.0);
        }
      }
    }
  }
  EXPECT_GT(reduced, 50);  // most boxes keep 4 live components
}

TEST(Duality, SparseDerivativesEqualTheFullSixComponentForm) {
  // The same reduced claims evaluated with every component of every coordinate live (zeros computed, as the
  // full form does): the sparse evaluation, which leaves out the terms with a zero factor, gives the same value
  // and gradient enclosures bit for bit, on every side of every hypothesis and of the conclusion.
  Rng rng(11);
  long compared = 0;
  for (ClaimId id : {ClaimId::prop1_boundary, ClaimId::prop2_boundary, ClaimId::thm5_boundary, ClaimId::thm6_boundary,
                     ClaimId::cor1_boundary, ClaimId::prop1_everywhere, ClaimId::thm6_everywhere}) {
    const verify::Claim claim = verify::make_claim(id, bundled("thesis-4.4"));
    const int n = verify::claim_dimension(id) - 2;
    const auto k = claim.constants.cast<detail::IntervalDual>();
    const VelocityBox box{
        Vec2(claim.variables[static_cast<std::size_t>(n)].lo, claim.variables[static_cast<std::size_t>(n + 1)].lo),
        Vec2(claim.variables[static_cast<std::size_t>(n)].hi, claim.variables[static_cast<std::size_t>(n + 1)].hi)};
    for (int trial = 0; trial < 100; ++trial) {
      std::array<detail::IntervalDual, 4> sparse, full;
      RoundingGuard guard;
      for (int i = 0; i < n; ++i) {
        const auto& var = claim.variables[static_cast<std::size_t>(i)];
        const double a = rng.uniform(var.lo, var.hi), w = 0.1 * (var.hi - var.lo) * rng.uniform(0, 1);
        const Interval x(a, std::min(var.hi, a + w));
        sparse[static_cast<std::size_t>(i)] = detail::IntervalDual::variable(x, i);
        full[static_cast<std::size_t>(i)] = detail::IntervalDual::variable(x, i);
        full[static_cast<std::size_t>(i)].live = (1u << detail::kDualDim) - 1;  // its zero components computed
      }
      const double lambda = rng.uniform(0, 2);
      verify::ClaimValues<detail::IntervalDual> gs, gf;
      try {
        gs = dual_claim(claim.id, claim.options, k, box, lambda, sparse.data());
        gf = dual_claim(claim.id, claim.options, k, box, lambda, full.data());
      } catch (const UndecidedBranch&) {
        continue;  // straddles the circle chart's branch
      }
      auto same = [&](const detail::IntervalDual& s, const detail::IntervalDual& f) {
        ASSERT_EQ(s.v.lo(), f.v.lo());
        ASSERT_EQ(s.v.hi(), f.v.hi());
        for (std::size_t j = 0; j < static_cast<std::size_t>(detail::kDualDim); ++j) {
          ASSERT_EQ(s.d[j].lo(), f.d[j].lo()) << verify::claim_name(id) << " component " << j;
          ASSERT_EQ(s.d[j].hi(), f.d[j].hi()) << verify::claim_name(id) << " component " << j;
          if (!s.has(j)) {
            ASSERT_TRUE(s.d[j].lo() == 0.0 && s.d[j].hi() == 0.0);
          }
        }
        ++compared;
      };
      for (int h = 0; h < gs.num_hypotheses; ++h) {
        same(gs.hypotheses[static_cast<std::size_t>(h)].lhs, gf.hypotheses[static_cast<std::size_t>(h)].lhs);
        same(gs.hypotheses[static_cast<std::size_t>(h)].rhs, gf.hypotheses[static_cast<std::size_t>(h)].rhs);
      }
      same(gs.conclusion.lhs, gf.conclusion.lhs);
      same(gs.conclusion.rhs, gf.conclusion.rhs);
    }
  }
  EXPECT_GT(compared, 3000);
}

TEST(Duality, VelocityVerticesContainTheAdmittedMaximum) {
  // max a_cᵀv over {v ∈ U_ad : ‖v‖ ≤ k_b, a_Fᵀv ≤ b_F} is attained at one of the candidates: the best admitted
  // candidate is at least every sampled admitted velocity's a_cᵀv.
  Rng rng(17);
  const VelocityBox box{Vec2(-0.5, -0.4), Vec2(0.5, 0.6)};
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double kb = trial % 2 == 0 ? 0.6 : 0.9;  // the ball cuts the box's corners, or contains the box
    const Vec2 a_c(rng.uniform(-2, 2), rng.uniform(-2, 2)), a_f(rng.uniform(-2, 2), rng.uniform(-2, 2));
    const double b_f = rng.uniform(-0.8, 0.5);
    auto admitted = [&](const Vec2& v, double slack) {
      return box.contains(v) && v.norm() <= kb + slack && a_f.dot(v) <= b_f + slack;
    };
    double best = -std::numeric_limits<double>::infinity();
    for (const Vec2& v : velocity_vertices(a_f, b_f, box, kb, a_c))
      if (admitted(v, 1e-12)) best = std::max(best, a_c.dot(v));
    double sampled = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < 2000; ++k) {
      const Vec2 v(rng.uniform(box.lo(0), box.hi(0)), rng.uniform(box.lo(1), box.hi(1)));
      if (admitted(v, 0.0)) sampled = std::max(sampled, a_c.dot(v));
    }
    if (!std::isfinite(sampled)) continue;
    ASSERT_TRUE(std::isfinite(best)) << "trial " << trial;
    ASSERT_GE(best, sampled - 1e-9) << "trial " << trial;
    ++compared;
  }
  EXPECT_GT(compared, 150);
}

TEST(Duality, AttainedViolationLiesBetweenTheSampledMaximumAndTheDualBound) {
  // attained_violation(y) is the claim's violation at an admitted (y, v), so at most the dual bound of every
  // λ ≥ 0 (weak duality), and at least the violation of every sampled admitted v at y (v the LP's maximizer).
  Rng rng(19);
  int finite = 0;
  for (ClaimId id :
       {ClaimId::prop1_boundary, ClaimId::thm5_boundary, ClaimId::thm6_boundary, ClaimId::prop2_everywhere}) {
    const verify::Claim claim = verify::make_claim(id, bundled("thesis-4.4"));
    const int n = verify::claim_dimension(id) - 2;
    const VelocityBox box{
        Vec2(claim.variables[static_cast<std::size_t>(n)].lo, claim.variables[static_cast<std::size_t>(n + 1)].lo),
        Vec2(claim.variables[static_cast<std::size_t>(n)].hi, claim.variables[static_cast<std::size_t>(n + 1)].hi)};
    const double kb = claim.constants.speed_bound;
    for (int trial = 0; trial < 300; ++trial) {
      std::array<double, 6> x{};
      for (int i = 0; i < n; ++i) {
        const auto& var = claim.variables[static_cast<std::size_t>(i)];
        x[static_cast<std::size_t>(i)] = rng.uniform(var.lo, var.hi);
      }
      const double att = attained_violation(claim, ClaimSymmetry::none, x.data());
      double sampled = -std::numeric_limits<double>::infinity();
      for (int k = 0; k < 600; ++k) {
        x[static_cast<std::size_t>(n)] = rng.uniform(box.lo(0), box.hi(0));
        x[static_cast<std::size_t>(n + 1)] = rng.uniform(box.lo(1), box.hi(1));
        const verify::ClaimValues<double> v =
            verify::evaluate_claim(claim.id, claim.constants, claim.options, x.data());
        bool holds = true;
        for (int h = 0; h < v.num_hypotheses && holds; ++h) {
          const auto& hyp = v.hypotheses[static_cast<std::size_t>(h)];
          holds = hyp.by_construction || hyp.lhs - hyp.rhs <= -1e-9;
        }
        if (holds) sampled = std::max(sampled, v.violation());
      }
      if (std::isfinite(sampled)) {
        ASSERT_TRUE(std::isfinite(att)) << verify::claim_name(id) << " trial " << trial;
        ASSERT_GE(att, sampled - 1e-9) << verify::claim_name(id) << " trial " << trial;
      }
      if (!std::isfinite(att)) continue;
      ++finite;
      const verify::ClaimInInput<double> s = claim_in_input(claim.id, claim.constants, x.data());
      for (double lam : {dual_multiplier(s.conclusion.a, s.admitted.a, s.admitted.b, box, kb), 0.0,
                         rng.uniform(0.0, 3.0), rng.uniform(0.0, 30.0)}) {
        const Vec2 q = s.conclusion.a - lam * s.admitted.a;
        const double bound = lam * s.admitted.b + std::min(box_support<double>(q, box), kb * q.norm()) - s.conclusion.b;
        ASSERT_LE(att, bound + 1e-9) << verify::claim_name(id) << " trial " << trial << " lambda " << lam;
      }
    }
  }
  EXPECT_GT(finite, 200);
}

TEST(Duality, OnlyFamilyClaims) {
  EXPECT_TRUE(is_linear_in_input(ClaimId::thm6_everywhere));
  EXPECT_FALSE(is_linear_in_input(ClaimId::thm5_inclusion));
  EXPECT_THROW(prove_by_duality(verify::make_claim(ClaimId::lipschitz_linear, bundled("example1"))),
               std::invalid_argument);
}

}  // namespace
}  // namespace relsafe::certify
