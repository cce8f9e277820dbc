// Joint feasibility of k neighbours (certify/joint_feasibility.hpp): the crowding limit matches the
// closed forms, the claim is falsified below it with two opposite neighbours that the core's QP also
// finds infeasible, proved beyond it (random crowds then keep v = 0), and never proved just below it.
#include "relsafe/certify/joint_feasibility.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "relsafe/certify/certificate.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/core/safety_qp.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/testing/bundled.hpp"

namespace relsafe::certify {
namespace {

using relsafe::testing::bundled;

/// b(d*) = 0 solved by hand for each family of conditions.hpp (α linear, wα > 0).
double closed_form_crowding_limit(Family f, const ConditionParams<double>& c) {
  const double wa = c.w * c.alpha, R = c.R, g = c.gamma;
  switch (f) {
    case Family::cor1: return 2 * R;
    case Family::prop1: return g + std::sqrt(4 * R * R + g * c.kb / wa);
    case Family::prop2: return std::sqrt((2 * R + g) * (2 * R + g) + g * c.kb / wa);
    case Family::thm5:
      return std::sqrt(4 * R * R + (2 * c.alpha * c.gamma_h * c.M * c.M + 2 * c.gamma_h * c.M * c.Mdot) / wa);
    case Family::thm5_decay:  // the corrected condition: half of (4.12)'s margin (docs/theory.md)
      return std::sqrt(4 * R * R + (c.alpha * c.gamma_h * c.M * c.M + c.gamma_h * c.M * c.Mdot) / wa);
    case Family::thm6: return std::sqrt(4 * R * R + 2 / c.eta * thm6_expected_gamma1(c.m1, c.m2, c) / wa);
    default: return NAN;
  }
}

std::vector<HalfPlane<double>> halfplanes(Family f, const ParameterSet& ps, int robot, const std::vector<Vec2>& at) {
  const ConditionParams<double> c = family_constants(f, ps, robot);
  std::vector<HalfPlane<double>> planes;
  for (const Vec2& p : at) planes.push_back(family_halfplane(f, p, c));
  return planes;
}

TEST(JointFeasibility, CrowdingLimitMatchesTheClosedForms) {
  for (const char* name : {"thesis-4.4", "thesis-5.2", "example1"}) {
    const ParameterSet ps = bundled(name);
    for (int robot : {1, 2})
      for (Family f : feasibility_families()) {
        SCOPED_TRACE(fmt::format("{} robot {} {}", name, robot, family_name(f)));
        const double expected = closed_form_crowding_limit(f, family_constants(f, ps, robot));
        const std::optional<double> d_star = crowding_limit(f, ps, robot);
        if (expected > ps.rho_max) {
          EXPECT_FALSE(d_star.has_value());
        } else {
          ASSERT_TRUE(d_star.has_value());
          EXPECT_NEAR(*d_star, expected, 1e-9 * (1 + expected));
        }
      }
  }
}

TEST(JointFeasibility, FalsifiedBelowTheCrowdingLimitByTwoOppositeNeighbours) {
  const ParameterSet ps = bundled("thesis-4.4");
  int two_opposite = 0;
  for (Family f : feasibility_families()) {
    SCOPED_TRACE(std::string(family_name(f)));
    const double d = default_joint_distance(ps, 1);
    ASSERT_DOUBLE_EQ(d, 2 * ps.R);
    const JointFeasibility j = decide_joint_feasibility(f, ps, 1, {});
    const double d_star = crowding_limit(f, ps, 1).value();
    if (d_star <= d) {
      EXPECT_EQ(j.status, ProofStatus::proved);
      continue;
    }
    ASSERT_EQ(j.status, ProofStatus::falsified);
    ASSERT_TRUE(j.exact.has_value());
    EXPECT_TRUE(j.exact->counterexample());
    ASSERT_TRUE(j.failing_k.has_value());
    ASSERT_EQ(j.witness.size(), static_cast<std::size_t>(*j.failing_k));
    for (const Vec2& p : j.witness) EXPECT_GE(p.norm(), d);
    // The core's exact QP, the one filter_velocity_neighbours runs, agrees: no admissible input.
    const auto planes = halfplanes(f, ps, 1, j.witness);
    EXPECT_EQ(solve_box_halfplanes_qp(Vec2(0.1, 0.2), planes, ps.limits.v.lo, ps.limits.v.hi).status,
              QpStatus::infeasible);
    if (*j.failing_k == 2) {
      ++two_opposite;
      EXPECT_EQ(j.witness[1], -j.witness[0]);
      EXPECT_EQ(j.largest_proved_k, 1);
      // and either neighbour alone leaves an input (k = 1 is proved)
      for (const Vec2& p : j.witness)
        EXPECT_TRUE(solve_box_halfplanes_qp(Vec2(0.1, 0.2), halfplanes(f, ps, 1, {p}), ps.limits.v.lo, ps.limits.v.hi)
                        .feasible());
    } else {
      EXPECT_EQ(j.largest_proved_k, 0);
    }
  }
  EXPECT_GE(two_opposite, 3);  // prop1, prop2 and thm5 on thesis-4.4
}

TEST(JointFeasibility, ProvedBeyondTheCrowdingLimitAndRandomCrowdsKeepZero) {
  const ParameterSet ps = bundled("thesis-4.4");
  Rng rng(11);
  for (Family f : feasibility_families()) {
    SCOPED_TRACE(std::string(family_name(f)));
    const double d = crowding_limit(f, ps, 1).value() + 0.01;
    const JointFeasibility j = decide_joint_feasibility(f, ps, 1, {.k_max = 8, .distance = d});
    ASSERT_EQ(j.status, ProofStatus::proved);
    EXPECT_EQ(j.largest_proved_k, 8);
    ASSERT_TRUE(j.margin.has_value());
    EXPECT_GE(*j.margin, 0.0);
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<Vec2> crowd;
      for (int k = 0; k < 8; ++k) {
        const double r = rng.uniform(d, ps.rho_max), th = rng.uniform(0, 2 * std::numbers::pi);
        crowd.emplace_back(r * std::cos(th), r * std::sin(th));
      }
      const auto planes = halfplanes(f, ps, 1, crowd);
      for (const auto& h : planes) ASSERT_GE(h.slack(Vec2::Zero()), 0.0);
      ASSERT_TRUE(solve_box_halfplanes_qp(Vec2(0.4, -0.3), planes, ps.limits.v.lo, ps.limits.v.hi).feasible());
    }
  }
}

TEST(JointFeasibility, PlantedFalseClaimJustBelowTheLimitIsNeverProved) {
  int planted = 0;
  for (const char* name : {"thesis-4.4", "thesis-5.2"}) {
    const ParameterSet ps = bundled(name);
    for (Family f : feasibility_families()) {
      SCOPED_TRACE(fmt::format("{} {}", name, family_name(f)));
      const std::optional<double> d_star = crowding_limit(f, ps, 1);
      if (!d_star || *d_star <= 0.1) continue;
      const double d = *d_star * (1 - 1e-6);  // b(d) < 0 by a hair: two opposite neighbours at d leave no input
      const JointFeasibility j = decide_joint_feasibility(f, ps, 1, {.k_max = 8, .distance = d});
      EXPECT_NE(j.status, ProofStatus::proved);
      EXPECT_LT(j.largest_proved_k, 8);
      const ConditionParams<double> c = family_constants(f, ps, 1);
      EXPECT_LT(family_halfplane<double>(f, Vec2(d, 0), c).b, 0.0);
      ++planted;
    }
  }
  EXPECT_GE(planted, 8);
}

TEST(JointFeasibility, OneNeighbourIsTheFeasibilityClaimBeyondD) {
  const ParameterSet ps = bundled("thesis-4.4");
  // prop2: one neighbour at >= 2R always leaves an input; thm6 does not (its b(2R) is below -min support).
  EXPECT_EQ(decide_joint_feasibility(Family::prop2, ps, 1, {.k_max = 1, .distance = {}}).status, ProofStatus::proved);
  const JointFeasibility thm6 = decide_joint_feasibility(Family::thm6, ps, 1, {.k_max = 1, .distance = {}});
  ASSERT_EQ(thm6.status, ProofStatus::falsified);
  ASSERT_EQ(thm6.failing_k, 1);
  EXPECT_TRUE(thm6.exact->counterexample());
  EXPECT_LT(
      qp_feasibility_margin<double>(Family::thm6, thm6.witness[0], family_constants(Family::thm6, ps, 1), ps.limits.v),
      0.0);
}

TEST(JointFeasibility, OppositeNeighboursCheckRefusesNonWitnesses) {
  const ParameterSet ps = bundled("thesis-4.4");
  const double d_star = crowding_limit(Family::prop2, ps, 1).value();
  EXPECT_TRUE(check_opposite_neighbours(Family::prop2, ps, 1, 1.0, Vec2(0.0, 1.2)).counterexample());
  EXPECT_FALSE(check_opposite_neighbours(Family::prop2, ps, 1, 1.0, Vec2(0.0, d_star + 1e-6)).counterexample());
  EXPECT_FALSE(check_opposite_neighbours(Family::prop2, ps, 1, 1.3, Vec2(0.0, 1.2)).counterexample());  // closer than d
}

TEST(JointFeasibility, CertificateReportsItOnlyWhenNamed) {
  const ParameterSet ps = bundled("thesis-4.4");
  const auto ids = certificate_claim_ids();
  EXPECT_EQ(std::count(ids.begin(), ids.end(), "qp.joint.prop2"), 0);
  CertifyOptions opt;
  opt.claims = {"qp.joint.prop2"};
  opt.threads = 1;
  const Certificate cert = certify_parameter_set(ps, "thesis-4.4.yaml", opt);
  ASSERT_EQ(cert.entries.size(), 1u);
  EXPECT_EQ(cert.entries[0].status, ProofStatus::falsified);
  ASSERT_EQ(cert.joint.size(), 1u);
  const nlohmann::json j = to_json(cert);
  EXPECT_EQ(j["qp_joint"][0]["largest_proved_k"], 1);
  EXPECT_EQ(j["qp_joint"][0]["failing_k"], 2);
  EXPECT_NEAR(j["qp_joint"][0]["crowding_limit"].get<double>(),
              closed_form_crowding_limit(Family::prop2, family_constants(Family::prop2, ps, 1)), 1e-9);
  EXPECT_NE(to_markdown(cert, "").find("## Joint feasibility"), std::string::npos);
  opt.joint_k_max = 0;
  EXPECT_THROW(certify_parameter_set(ps, "thesis-4.4.yaml", opt), InputError);
  opt.joint_k_max = 8;
  opt.joint_distance = ps.rho_max + 1;
  EXPECT_THROW(certify_parameter_set(ps, "thesis-4.4.yaml", opt), InputError);
}

TEST(JointFeasibility, SharesAreCertifiedOncePerDistinctShare) {
  const ParameterSet ps = bundled("thesis-4.4");
  CertifyOptions opt;
  opt.claims = {"qp.joint.prop2", "thm5.inclusion"};
  opt.shares = {0.25, 0.75, 0.25};
  opt.threads = 1;
  opt.falsifier_budget = 500;
  const Certificate cert = certify_parameter_set(ps, "thesis-4.4.yaml", opt);
  ASSERT_EQ(cert.entries.size(), 3u);  // the inclusion does not depend on w: once
  EXPECT_FALSE(cert.entries[0].share.has_value());
  ASSERT_EQ(cert.joint.size(), 2u);
  for (const JointFeasibility& j : cert.joint) {
    ASSERT_TRUE(j.share.has_value());
    ParameterSet with_w = ps;
    with_w.w = {*j.share, 1 - *j.share};
    // d* moves with the share, as the closed form with that w says
    EXPECT_NEAR(j.crowding_limit.value(),
                closed_form_crowding_limit(Family::prop2, family_constants(Family::prop2, with_w, 1)), 1e-9);
  }
  EXPECT_EQ(*cert.joint[0].share, 0.25);
  EXPECT_EQ(*cert.joint[1].share, 0.75);
  EXPECT_GT(*cert.joint[0].crowding_limit, *cert.joint[1].crowding_limit);  // a smaller share crowds sooner
  EXPECT_EQ(to_json(cert)["claims"][1]["share"], 0.25);
  opt.shares = {1.5};
  EXPECT_THROW(certify_parameter_set(ps, "thesis-4.4.yaml", opt), InputError);
}

}  // namespace
}  // namespace relsafe::certify
