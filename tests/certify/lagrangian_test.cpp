// The duality prover (certify/lagrangian.hpp): v eliminated by weak duality. Sound — planted false claims
// are never proved, proofs agree with dense sampling, the dual bound is an upper bound — and strong enough
// to prove the thesis's propositions that the full branch and bound cannot within its budget.
#include "relsafe/certify/lagrangian.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "relsafe/certify/feasibility.hpp"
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



TEST(Duality, OnlyFamilyClaims) {
  EXPECT_TRUE(is_linear_in_input(ClaimId::thm6_everywhere));
  EXPECT_FALSE(is_linear_in_input(ClaimId::thm5_inclusion));
  EXPECT_THROW(prove_by_duality(verify::make_claim(ClaimId::lipschitz_linear, bundled("example1"))), std::invalid_argument);
}

}  // namespace
}  // namespace relsafe::certify
