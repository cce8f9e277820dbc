// The interval branch-and-bound prover (certify/prover.hpp): soundness first. Claims that are theorems
// with a margin come out proved, and a proof is re-checked by dense sampling; planted false claims never
// come out proved; counterexample boxes yield exact-checked witnesses; results are deterministic.
#include "relsafe/certify/prover.hpp"

#include <gtest/gtest.h>

#include "certify_test_support.hpp"

#include <cmath>
#include <functional>
#include <string>

#include "relsafe/core/random.hpp"
#include "relsafe/verify/falsifier.hpp"

namespace relsafe::certify {
namespace {

using verify::Claim;
using verify::ClaimConstants;
using verify::ClaimId;

using namespace relsafe::certify::test_support;

TEST(Prover, ProvesProposition2BoundaryOnTheThesisSet) {
  const Claim claim = verify::make_claim(ClaimId::prop2_boundary, bundled("thesis-4.4"));
  const ProverResult r = prove(claim);
  ASSERT_EQ(r.status, ProofStatus::proved) << r.stopped_by;
  EXPECT_EQ(r.coverage, 1.0);
  ASSERT_TRUE(r.certified_margin.has_value());
  EXPECT_GE(*r.certified_margin, 0.0);
  expect_dense_samples_agree(claim, *r.certified_margin);
}

TEST(Prover, FindsAnExactCounterexampleToCorollary1OnExample1) {
  // The prover alone (no falsifier): a box on which Corollary 1's boundary claim certainly fails.
  const Claim claim = verify::make_claim(ClaimId::cor1_boundary, bundled("example1"));
  const ProverResult r = prove(claim);
  ASSERT_EQ(r.status, ProofStatus::falsified);
  ASSERT_TRUE(r.exact.has_value());
  EXPECT_TRUE(r.exact->counterexample());
  EXPECT_GT(r.exact->violation, 0.0);
  EXPECT_EQ(r.witness.size(), claim.variables.size());
}

TEST(Prover, SameBudgetSameResult) {
  const Claim claim = verify::make_claim(ClaimId::thm6_everywhere, bundled("thesis-4.4"));
  ProverOptions opt;
  opt.max_boxes = 30000;
  const ProverResult a = prove(claim, opt), b = prove(claim, opt);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.boxes, b.boxes);
  EXPECT_EQ(a.coverage, b.coverage);
  EXPECT_EQ(a.stopped_by, "box budget");
  EXPECT_LT(a.coverage, 1.0);
  EXPECT_GT(a.coverage, 0.0);
}

TEST(Prover, TightClaimIsNotProvedButNeverFalsified) {
  // lipschitz.linear with gamma_h = 2 rho_max is tight at p = q on the boundary of D: true, with no margin.
  const Claim claim = verify::make_claim(ClaimId::lipschitz_linear, bundled("thesis-4.4"));
  ProverOptions opt;
  opt.max_boxes = 20000;
  const ProverResult r = prove(claim, opt);
  EXPECT_EQ(r.status, ProofStatus::unknown);
}

TEST(Prover, EnclosureContainsTheExactSidesAtRandomPoints) {
  // Soundness of the interval evaluation itself: a random sub-box of the domain, a random point in it;
  // the exact sides at the point (verify's exact re-check) lie in the box's enclosure.
  const ParameterSet ps = bundled("thesis-4.4");
  Rng rng(7);
  for (verify::ClaimId id : verify::all_claim_ids()) {
    if (id == ClaimId::thm6_markov) continue;
    // The `.sampled` claims (7 coordinates) are proved through their share lemmas, everywhere claims
    // (certificate.cpp), not by this branch and bound.
    if (verify::claim_form(id) == verify::ClaimForm::sampled) continue;
    const Claim claim = verify::make_claim(id, ps);
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<double> lo, hi, x;
      for (const auto& var : claim.variables) {
        const double a = rng.uniform(var.lo, var.hi), b = rng.uniform(var.lo, var.hi);
        lo.push_back(std::min(a, b));
        hi.push_back(std::max(a, b));
        x.push_back(rng.uniform(lo.back(), hi.back()));
      }
      BoxEnclosure enc;
      try {
        enc = enclose(claim, lo, hi);
      } catch (const UndecidedBranch&) {
        continue;  // straddles the circle chart's branch: the prover splits such boxes
      }
      const verify::ExactEvaluation ev = verify::evaluate_exactly(claim, std::span<const double>(x));
      const double tol = 1e-12 * (1 + std::abs(ev.conclusion.lhs_approx) + std::abs(ev.conclusion.rhs_approx));
      const double viol = ev.conclusion.lhs_approx - ev.conclusion.rhs_approx;
      ASSERT_GE(viol, enc.violation.first - tol) << verify::claim_name(id);
      ASSERT_LE(viol, enc.violation.second + tol) << verify::claim_name(id);
      std::size_t k = 0;
      for (const auto& h : ev.hypotheses) {
        ASSERT_LT(k, enc.hypothesis_slack.size());
        const double s = h.lhs_approx - h.rhs_approx;
        const double t = 1e-12 * (1 + std::abs(h.lhs_approx) + std::abs(h.rhs_approx));
        ASSERT_GE(s, enc.hypothesis_slack[k].first - t) << verify::claim_name(id) << " " << h.name;
        ASSERT_LE(s, enc.hypothesis_slack[k].second + t) << verify::claim_name(id) << " " << h.name;
        ++k;
      }
    }
  }
}

TEST(Prover, PlantedFalseBoundaryClaimsAreNotProved) {
  // A light version of proofs_test's planted suite (that one runs with the budgets that prove the true
  // claims): the true prop2.boundary is proved within this budget, its planted variants are not.
  const ParameterSet ps = bundled("thesis-4.4");
  ProverOptions opt;
  opt.max_boxes = 60000;
  ASSERT_EQ(prove(verify::make_claim(ClaimId::prop2_boundary, ps), opt).status, ProofStatus::proved);
  for (const auto& mutate : std::vector<std::function<void(ClaimConstants<double>&)>>{
           [](ClaimConstants<double>& k) { k.condition.kb = 0.0; },       // γk_b dropped
           [](ClaimConstants<double>& k) { k.condition.gamma *= 0.5; }})  // margin shrunk
    EXPECT_NE(prove(planted(ClaimId::prop2_boundary, ps, mutate), opt).status, ProofStatus::proved);
}

}  // namespace
}  // namespace relsafe::certify

namespace relsafe::certify {
namespace {

/// The claim "lhs(x) ≤ rhs" on [0, 1], no hypotheses, as a relaxation (never confirmed as a witness).
BoxProblem problem_on_unit_interval(const char* name, double rhs, const std::function<Interval(const Interval&)>& lhs) {
  BoxProblem problem;
  problem.lo = {0.0};
  problem.hi = {1.0};
  problem.can_falsify = false;
  problem.evaluate = [name, rhs, lhs](const Interval* x) {
    verify::ClaimValues<Interval> v;
    v.conclusion = {name, false, lhs(x[0]), Interval(rhs)};
    return v;
  };
  problem.confirm = [](std::span<const double>, std::optional<verify::ExactEvaluation>&) { return false; };
  return problem;
}

/// Runs `problem` with the fall-back to margin 0 (recording the proof) and checks what every such pass must
/// show: proved, fallen back, margin 0 met, a certified margin set.
ProverResult prove_falling_back(const BoxProblem& problem, ProverOptions opt, ProofRecord& record) {
  opt.fall_back_to_zero_margin = true;
  opt.record = &record;
  ProverResult r = prove(problem, opt);
  EXPECT_EQ(r.status, ProofStatus::proved) << r.stopped_by;
  EXPECT_TRUE(r.fell_back);
  EXPECT_EQ(r.required_margin, 0.0);
  EXPECT_TRUE(r.certified_margin.has_value());
  return r;
}

TEST(Prover, MarginNotMetOnTheLastBoxIsNotAProof) {
  // violation(x) = −1 + 0.9·max{0, (x − c)/(1 − c)} on [0, 1], c = 1 − 5·10⁻⁵: the claim holds with
  // margin 0.1 (at x = 1), but the required margin 0.5 fails only on the last box of the depth-first
  // order, [1 − 2⁻¹⁵, 1]. Stopping there must not report the claim proved with the margin of the
  // boxes before it.
  constexpr double c = 1.0 - 5e-5;
  const BoxProblem problem = problem_on_unit_interval("ramp", 1.0, [](const Interval& x) {
    return Interval(0.9) * scalar_max(Interval((x - Interval(c)) / Interval(1.0 - c)), Interval(0.0));
  });
  ProverOptions opt;
  opt.required_margin = 0.5;
  const ProverResult strict = prove(problem, opt);
  EXPECT_EQ(strict.stopped_by, "margin not met");
  EXPECT_NE(strict.status, ProofStatus::proved);
  EXPECT_FALSE(strict.certified_margin.has_value());
  EXPECT_LT(strict.coverage, 1.0);
  // Without the required margin the same problem is proved, with a margin the last box does establish.
  opt.required_margin = 0.0;
  const ProverResult plain = prove(problem, opt);
  ASSERT_EQ(plain.status, ProofStatus::proved) << plain.stopped_by;
  ASSERT_TRUE(plain.certified_margin.has_value());
  EXPECT_LE(*plain.certified_margin, 0.1 + 1e-12);
  EXPECT_GE(*plain.certified_margin, 0.0);
  // With the fall-back the pass that stopped goes on at margin 0 in the same tree: proved, the margin 0 met.
  opt.required_margin = 0.5;
  ProofRecord record;
  const ProverResult fell = prove_falling_back(problem, opt, record);
  ASSERT_TRUE(fell.certified_margin.has_value());
  EXPECT_LE(*fell.certified_margin, 0.1 + 1e-12);
  EXPECT_LE(fell.boxes, strict.boxes + plain.boxes);
  for (const ProofLeaf& leaf : record.leaves) EXPECT_LE(leaf.bound, -*fell.certified_margin);
}

/// violation(x) = x² − x − 0.01 on [0, 1] (largest value −0.01, at both ends): the natural enclosure needs
/// boxes of width about √(0.01 − m) at the ends to certify a margin m.
BoxProblem quadratic_problem() {
  return problem_on_unit_interval("quadratic", 0.01, [](const Interval& x) { return Interval(x * x - x); });
}

TEST(Prover, FallBackToZeroMarginAfterTheBoxBudget) {
  const BoxProblem problem = quadratic_problem();
  ProverOptions opt;
  opt.required_margin = 0.0099999;  // true (the margin is 0.01), but it needs boxes of width 3e-4 at both ends
  opt.max_boxes = 40;
  const ProverResult strict = prove(problem, opt);
  ASSERT_EQ(strict.stopped_by, "box budget");
  ASSERT_NE(strict.status, ProofStatus::proved);
  ProofRecord record;
  const ProverResult fell = prove_falling_back(problem, opt, record);
  EXPECT_GT(fell.boxes, opt.max_boxes);  // a fresh budget for the margin 0
  EXPECT_LE(fell.boxes, 2 * opt.max_boxes);
  ASSERT_TRUE(fell.certified_margin.has_value());
  EXPECT_GE(*fell.certified_margin, 0.0);
  EXPECT_LE(*fell.certified_margin, 0.01 + 1e-12);
  // every leaf met margin 0, the ones decided before the fall-back the required margin
  ASSERT_FALSE(record.leaves.empty());
  EXPECT_LE(record.leaves.front().bound, -0.0099999);
  for (const ProofLeaf& leaf : record.leaves) EXPECT_LE(leaf.bound, 0.0);
  // A pass that met its margin does not fall back.
  opt.required_margin = 0.005;
  opt.max_boxes = 4000;
  opt.fall_back_to_zero_margin = true;
  const ProverResult met = prove(problem, opt);
  ASSERT_EQ(met.status, ProofStatus::proved);
  EXPECT_FALSE(met.fell_back);
  EXPECT_EQ(met.required_margin, 0.005);
}

TEST(Prover, FallsBackOnATinyBoxOnlyWithAPointOutOfReach) {
  // violation(x) = −1 + K·g(x) − K·g(x), g(x) = max{0, x − c}: −1 everywhere (margin 1), but its natural
  // enclosure on a box reaching past c is widened by 2K·(hi − c), so at margin 0.5 the boxes of width
  // 2⁻¹⁴ ≈ 6·10⁻⁵ (< 10⁻⁴) there meet the hypotheses with less than the margin, and those of width 2⁻¹⁵ meet it.
  constexpr double c = 1.0 - 1e-3, K = 1e4;
  BoxProblem problem = problem_on_unit_interval("loose", 1.0, [](const Interval& x) {
    const Interval g = scalar_max(Interval(x - Interval(c)), Interval(0.0));
    return Interval(Interval(K) * g - Interval(K) * g);
  });
  ProverOptions opt;
  opt.required_margin = 0.5;
  opt.max_boxes = 20000;
  ProofRecord record;
  // No check of a point: the tiny box is taken for one out of reach, so the pass falls back to margin 0.
  const ProverResult without = prove_falling_back(problem, opt, record);
  // The honest check (the point's violation, −1, meets the margin): the pass splits on and meets the margin.
  long checked = 0;
  problem.attained_violation = [&checked](const double*) {
    ++checked;
    return -1.0;
  };
  opt.fall_back_to_zero_margin = true;
  const ProverResult with = prove(problem, opt);
  ASSERT_EQ(with.status, ProofStatus::proved) << with.stopped_by;
  EXPECT_FALSE(with.fell_back);
  EXPECT_EQ(with.required_margin, 0.5);
  ASSERT_TRUE(with.certified_margin.has_value());
  EXPECT_GE(*with.certified_margin, 0.5);
  EXPECT_GT(checked, 0);
  EXPECT_GT(with.boxes, 0);
  // A point out of reach (violation −0.1 > −0.5): the pass falls back at once, as without the check.
  problem.attained_violation = [](const double*) { return -0.1; };
  ProofRecord record2;
  const ProverResult out_of_reach = prove_falling_back(problem, opt, record2);
  EXPECT_EQ(out_of_reach.boxes, without.boxes);
  EXPECT_EQ(out_of_reach.certified_margin, without.certified_margin);
  // Without the fall-back (relsafe certify) the check is not used: the pass stops, margin not met.
  problem.attained_violation = [](const double*) { return -1.0; };
  opt.fall_back_to_zero_margin = false;
  const ProverResult strict = prove(problem, opt);
  EXPECT_EQ(strict.stopped_by, "margin not met");
  EXPECT_NE(strict.status, ProofStatus::proved);
}

}  // namespace
}  // namespace relsafe::certify
