// The duality prover (certify/lagrangian.hpp): v eliminated by weak duality. Sound — planted false claims
// are never proved, proofs agree with dense sampling, the dual bound is an upper bound — and strong enough
// to prove the thesis's propositions that the full branch and bound cannot within its budget.
#include "relsafe/certify/lagrangian.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "relsafe/core/random.hpp"

namespace relsafe::certify {
namespace {

using verify::ClaimConstants;
using verify::ClaimId;

ParameterSet bundled(const std::string& name) {
  return load_parameter_set(std::string(RELSAFE_SOURCE_DIR) + "/examples/params/" + name + ".yaml");
}

double support_box(const Vec2& q, const VelocityBox& box) {
  return std::max(q(0) * box.lo(0), q(0) * box.hi(0)) + std::max(q(1) * box.lo(1), q(1) * box.hi(1));
}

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
    const double bound = lam * b_f + std::min(support_box(q, box), kb * q.norm());
    for (int s = 0; s < 400; ++s) {
      const Vec2 v(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
      if (v.norm() > kb || a_f.dot(v) > b_f) continue;
      ASSERT_LE(a_c.dot(v), bound + 1e-12);
    }
  }
}

TEST(Duality, ProvesTheThesisPropositionsWithAMargin) {
  ParameterSet ps = bundled("thesis-4.4");
  ps.rho_max = 3.0;  // a smaller domain keeps the test fast; the certificate runs on the file's 8 m
  for (ClaimId id : {ClaimId::prop2_boundary, ClaimId::prop2_everywhere, ClaimId::prop1_boundary, ClaimId::thm5_boundary,
                     ClaimId::thm6_boundary, ClaimId::thm6_everywhere}) {
    const verify::Claim claim = verify::make_claim(id, ps);
    SCOPED_TRACE(std::string(verify::claim_name(id)));
    const ProverResult r = prove_by_duality(claim);
    ASSERT_EQ(r.status, ProofStatus::proved) << r.stopped_by << ", coverage " << r.coverage;
    ASSERT_TRUE(r.certified_margin.has_value());
    EXPECT_GE(*r.certified_margin, 0.0);
    // dense samples of the full claim (v included) agree with the certified margin
    Rng rng(11);
    std::vector<double> x(claim.variables.size());
    int satisfying = 0;
    for (int s = 0; s < 100000; ++s) {
      for (std::size_t i = 0; i < x.size(); ++i) x[i] = rng.uniform(claim.variables[i].lo, claim.variables[i].hi);
      const auto v = verify::evaluate(claim, x);
      bool holds = true;
      for (int i = 0; i < v.num_hypotheses && holds; ++i) {
        const auto& h = v.hypotheses[static_cast<std::size_t>(i)];
        if (!h.by_construction && h.lhs > h.rhs) holds = false;
      }
      if (!holds) continue;
      ++satisfying;
      ASSERT_LE(v.violation(), -*r.certified_margin + 1e-9);
    }
    EXPECT_GT(satisfying, 0);
  }
}

TEST(Duality, PlantedFalseClaimsAreNeverProved) {
  for (const char* set : {"example1", "thesis-4.4"}) {
    SCOPED_TRACE(set);
    ParameterSet ps = bundled(set);
    ps.rho_max = 3.0;
    const std::vector<std::pair<ClaimId, std::function<void(ClaimConstants<double>&)>>> planted = {
        {ClaimId::prop2_boundary, [](ClaimConstants<double>& k) { k.condition.kb = 0.0; }},
        {ClaimId::prop2_everywhere, [](ClaimConstants<double>& k) { k.condition.kb = 0.0; }},
        {ClaimId::prop1_boundary, [](ClaimConstants<double>& k) { k.condition.kb = 0.0; }},
        {ClaimId::prop2_boundary, [](ClaimConstants<double>& k) { k.condition.gamma = -k.condition.gamma; }},
        {ClaimId::prop2_everywhere, [](ClaimConstants<double>& k) { k.condition.gamma *= 0.5; }},
        {ClaimId::thm5_boundary, [](ClaimConstants<double>& k) { k.condition.M = 0.0; }},
        {ClaimId::cor1_boundary, [](ClaimConstants<double>&) {}},  // Corollary 1 itself is false here
        {ClaimId::cor1_everywhere, [](ClaimConstants<double>&) {}},
    };
    ProverOptions opt;
    opt.max_boxes = 40000;
    for (const auto& [id, mutate] : planted) {
      verify::Claim claim = verify::make_claim(id, ps);
      mutate(claim.constants);
      SCOPED_TRACE(std::string(verify::claim_name(id)));
      EXPECT_NE(prove_by_duality(claim, opt).status, ProofStatus::proved);
    }
  }
}

TEST(Duality, OnlyFamilyClaims) {
  EXPECT_TRUE(is_linear_in_input(ClaimId::thm6_everywhere));
  EXPECT_FALSE(is_linear_in_input(ClaimId::thm5_inclusion));
  EXPECT_THROW(prove_by_duality(verify::make_claim(ClaimId::lipschitz_linear, bundled("example1"))), std::invalid_argument);
}

}  // namespace
}  // namespace relsafe::certify
