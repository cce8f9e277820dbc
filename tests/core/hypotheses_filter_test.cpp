// The multi-hypothesis safety filter (safety_filter.hpp, filter_velocity_hypotheses): the same
// conditions.hpp half-plane at every heavy hypothesis, one exact QP.
#include <gtest/gtest.h>

#include "relsafe/core/random.hpp"
#include "relsafe/core/safety_filter.hpp"

namespace relsafe {
namespace {

FilterConfig config(Family f) {
  FilterConfig c;
  c.family = f;
  c.params = ConditionParams<double>{0.5, 0.5, 0.5, 0.3, 0.7072, 0.5, 0.1, 0.0, 16.0, 0.125, 0.02};
  return c;
}

TEST(HypothesesFilter, OneHypothesisIsTheSingleFilterBitForBit) {
  Rng rng(1);
  for (Family f : {Family::cor1, Family::prop1, Family::prop2, Family::thm5, Family::thm6}) {
    FilterConfig c = config(f);
    for (int trial = 0; trial < 500; ++trial) {
      const Vec2 p(rng.uniform(-3, 3), rng.uniform(-3, 3)), v_ref(rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8));
      const Mat2 P = rng.uniform(0.001, 0.2) * Mat2::Identity();
      const HypothesisEstimate h{p, P, 1.0};
      const FilterOutput a = filter_velocity(c, v_ref, p, 1.0, P);
      const HypothesesFilterOutput b = filter_velocity_hypotheses(c, v_ref, std::span(&h, 1), 1.0, 0.01);
      ASSERT_EQ(a.v, b.v);
      ASSERT_EQ(a.feasible, b.feasible);
      ASSERT_EQ(a.constraint_value, b.constraint_value);
      ASSERT_EQ(b.count, 1);
    }
  }
}

TEST(HypothesesFilter, EnforcesEveryHeavyHypothesis) {
  Rng rng(2);
  int both_binding = 0;
  for (Family f : {Family::cor1, Family::prop2, Family::thm6}) {
    const FilterConfig c = config(f);
    for (int trial = 0; trial < 1000; ++trial) {
      // A pose and its thesis-layout twin (p_x, −p_y), both heavy.
      const Vec2 p(rng.uniform(-1.5, 1.5), rng.uniform(-2.5, -0.8));
      const std::array<HypothesisEstimate, 2> hs{HypothesisEstimate{p, 0.02 * Mat2::Identity(), 0.6},
                                                 HypothesisEstimate{Vec2(p.x(), -p.y()), 0.03 * Mat2::Identity(), 0.4}};
      const Vec2 v_ref(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
      const HypothesesFilterOutput out = filter_velocity_hypotheses(c, v_ref, hs, 1.0, 0.01);
      ASSERT_EQ(out.count, 2);
      ASSERT_TRUE(out.active);
      if (!out.feasible) continue;
      for (int k = 0; k < 2; ++k) {
        // Each constraint is the family's own half-plane at that hypothesis (thm6: its own moments).
        ConditionParams<double> ck = c.params;
        if (f == Family::thm6) {
          const ErrorMoments m = moments_from_covariance(hs[static_cast<std::size_t>(k)].P_pp);
          ck.m1 = m.m1;
          ck.m2 = m.m2;
        }
        const HalfPlane<double> hp = family_halfplane<double>(f, hs[static_cast<std::size_t>(k)].p_hat, ck);
        ASSERT_EQ(out.constraints[static_cast<std::size_t>(k)].b, hp.b);
        ASSERT_GE(hp.slack(out.v), -1e-12);
      }
      both_binding += (out.constraints[0].slack(out.v) < 1e-9 && out.constraints[1].slack(out.v) < 1e-9) ? 1 : 0;
      ASSERT_TRUE(c.box.contains(out.v));
    }
  }
  EXPECT_GT(both_binding, 0) << "vertex solutions with both hypotheses binding must occur";
}

TEST(HypothesesFilter, LightHypothesesAreNotEnforcedButTheHeaviestAlwaysIs) {
  const FilterConfig c = config(Family::cor1);
  const std::array<HypothesisEstimate, 2> hs{HypothesisEstimate{Vec2(0.0, -1.2), Mat2::Identity() * 0.01, 0.005},
                                             HypothesisEstimate{Vec2(0.0, 1.2), Mat2::Identity() * 0.01, 0.995}};
  const HypothesesFilterOutput out = filter_velocity_hypotheses(c, Vec2(0.0, 0.5), hs, 1.0, 0.01);
  ASSERT_EQ(out.count, 1);
  EXPECT_EQ(out.hypothesis[0], 1);
  const HypothesesFilterOutput all = filter_velocity_hypotheses(c, Vec2(0.0, 0.5), hs, 1.0, 0.001);
  EXPECT_EQ(all.count, 2);
  const HypothesesFilterOutput far = filter_velocity_hypotheses(c, Vec2(0.0, 0.5), hs, 3.0, 0.001);
  EXPECT_FALSE(far.active) << "above the activation range nothing is filtered";
  EXPECT_EQ(far.v, Vec2(0.0, 0.5));
}

TEST(HypothesesFilter, MomentInflationScalesTheCovarianceForThm6Only) {
  FilterConfig c = config(Family::thm6);
  const Mat2 P = 0.02 * Mat2::Identity();
  const FilterOutput base = filter_velocity(c, Vec2(0.0, -0.5), Vec2(0.0, -1.5), 1.0, P);
  c.moment_inflation = 4.0;
  const FilterOutput inflated = filter_velocity(c, Vec2(0.0, -0.5), Vec2(0.0, -1.5), 1.0, P);
  const FilterOutput by_hand = [&] {
    FilterConfig d = config(Family::thm6);
    return filter_velocity(d, Vec2(0.0, -0.5), Vec2(0.0, -1.5), 1.0, 4.0 * P);
  }();
  EXPECT_EQ(inflated.constraint.b, by_hand.constraint.b);
  EXPECT_LT(inflated.constraint.b, base.constraint.b);
  FilterConfig p2 = config(Family::prop2);
  const double b = filter_velocity(p2, Vec2::Zero(), Vec2(0.0, -1.5), 1.0, P).constraint.b;
  p2.moment_inflation = 4.0;
  EXPECT_EQ(filter_velocity(p2, Vec2::Zero(), Vec2(0.0, -1.5), 1.0, P).constraint.b, b);
}

}  // namespace
}  // namespace relsafe
