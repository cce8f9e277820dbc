#pragma once
// Shared by the certify tests: the bundled parameter sets, planted false claims and the dense-sampling
// check of a proof.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "relsafe/certify/certificate.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/verify/claims.hpp"
#include "relsafe/testing/bundled.hpp"

namespace relsafe::certify::test_support {

using verify::Claim;
using verify::ClaimConstants;
using verify::ClaimId;

using relsafe::testing::bundled;

inline Claim planted(ClaimId id, const ParameterSet& ps, const std::function<void(ClaimConstants<double>&)>& mutate) {
  Claim c = verify::make_claim(id, ps);
  mutate(c.constants);
  return c;
}

/// Uniform samples of the claim's box: where the hypotheses hold in double, the violation is at most
/// −margin (up to rounding). A proof that this contradicts is wrong.
inline void expect_dense_samples_agree(const Claim& claim, double certified_margin, int samples = 200000) {
  Rng rng(2024);
  std::vector<double> x(claim.variables.size());
  int satisfying = 0;
  for (int s = 0; s < samples; ++s) {
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = rng.uniform(claim.variables[i].lo, claim.variables[i].hi);
    const auto v = verify::evaluate(claim, x);
    bool holds = true;
    for (int i = 0; i < v.num_hypotheses && holds; ++i) {
      const auto& h = v.hypotheses[static_cast<std::size_t>(i)];
      if (!h.by_construction && h.lhs > h.rhs) holds = false;
    }
    if (!holds) continue;
    ++satisfying;
    ASSERT_LE(v.violation(), -certified_margin + 1e-9) << verify::claim_name(claim.id) << " at sample " << s;
  }
  EXPECT_GT(satisfying, 0) << "no sample satisfied the hypotheses of " << verify::claim_name(claim.id);
}

/// Certificate options for the tests: a box budget that binds (never the clock), a small falsifier budget.
inline CertifyOptions quick(std::vector<std::string> claims, int threads) {
  CertifyOptions o;
  o.claims = std::move(claims);
  o.max_boxes = 400000;
  o.budget_seconds = 3600;  // the box budget binds: results must not depend on timing
  o.falsifier_budget = 3000;
  o.threads = threads;
  return o;
}

}  // namespace relsafe::certify::test_support
