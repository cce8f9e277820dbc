// falsifier.hpp: the search finds the thesis's counterexamples (Example 1 from the tool, not from a
// fixture), reports no violation on the claims that are theorems, never reports a worst case sitting
// exactly on the bound, falsifies planted false claims, beats random sampling, and is deterministic.
#include "relsafe/verify/falsifier.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include "relsafe/core/random.hpp"
#include "relsafe/verify/exact.hpp"
#include "relsafe/testing/bundled.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::verify;

using relsafe::testing::bundled;

FalsifierOptions small(long budget = 4000) {
  FalsifierOptions o;
  o.budget = budget;
  o.seed = 7;
  return o;
}

void expect_exact_counterexample(const ClaimResult& r) {
  ASSERT_EQ(r.verdict, Verdict::falsified) << claim_name(r.id) << ": " << r.note;
  ASSERT_TRUE(r.exact.has_value());
  EXPECT_TRUE(r.exact->counterexample());
  EXPECT_TRUE(r.max_violation_is_exact);
  ASSERT_TRUE(r.max_violation.has_value());
  EXPECT_GT(*r.max_violation, 0.0);
}

TEST(Falsifier, FindsExample1OnCorollary1Boundary) {
  const ParameterSet ps = bundled("example1");
  const Claim claim = make_claim(ClaimId::cor1_boundary, ps);
  const ClaimResult r = falsify(claim, small(6000));
  expect_exact_counterexample(r);
  const ExactEvaluation again = evaluate_exactly(claim, r.witness);
  EXPECT_TRUE(again.counterexample());
  // An instance of Example 1's kind: the truth on the boundary (|p| = 2R = 1), the estimate outside C,
  // Corollary 1 admits v at the estimate, and v pushes towards the other robot. The largest violation
  // is 2R·k_b = 1 (v parallel to p), which Example 1 attains.
  const ClaimValues<double> v = evaluate(claim, approximations(r.witness));
  const Vec2 p_hat = v.quantities[0], p = v.quantities[2], vel = v.quantities[3];
  EXPECT_NEAR(p.norm(), 1.0, 1e-12);
  EXPECT_GT(p_hat.norm(), 1.0);
  EXPECT_GT(p.dot(vel), 0.0);
  EXPECT_NEAR(*r.max_violation, 1.0, 1e-6);
}

TEST(Falsifier, FalsifiesCorollary1EverywhereOnExample1) {
  const ClaimResult r = falsify(make_claim(ClaimId::cor1_everywhere, bundled("example1")), small());
  expect_exact_counterexample(r);
}

TEST(Falsifier, NoViolationOnThePropositions) {
  // Proposition 1 (both forms) and Proposition 2's Nagumo form are theorems for every parameter set.
  for (const char* set : {"example1", "thesis-4.4"}) {
    const ParameterSet ps = bundled(set);
    for (ClaimId id : {ClaimId::prop1_boundary, ClaimId::prop1_everywhere, ClaimId::prop2_boundary}) {
      const ClaimResult r = falsify(make_claim(id, ps), small());
      EXPECT_EQ(r.verdict, Verdict::no_violation_found) << set << " " << claim_name(id);
      ASSERT_TRUE(r.max_violation.has_value()) << set << " " << claim_name(id);
      EXPECT_LE(*r.max_violation, 0.0);
    }
  }
}

TEST(Falsifier, WorstCaseOnTheBoundIsNeverFalsified) {
  // Prop 1 everywhere with these constants attains violation 0 exactly at rational points:
  // p̂ = 3/2 u, e = −u, v = −3/2 u for a unit axis u (|p| = 1/2 solves wα r² + k_b r − 4R²wα = 0).
  ParameterSet ps = bundled("example1");
  ps.kb = 1.5;
  ps.limits.v.lo = Vec2(-2.0, -2.0);
  ps.limits.v.hi = Vec2(2.0, 2.0);
  const Claim claim = make_claim(ClaimId::prop1_everywhere, ps);
  const ExactEvaluation tight = evaluate_exactly(claim, std::vector<double>{1.5, 0.0, -1.0, 0.0, -1.5, 0.0});
  ASSERT_TRUE(tight.hypotheses_hold);
  EXPECT_EQ(tight.violation_exact, "0");
  EXPECT_FALSE(tight.counterexample());
  const ClaimResult r = falsify(claim, small(8000));
  EXPECT_EQ(r.verdict, Verdict::no_violation_found);
  ASSERT_TRUE(r.max_violation.has_value());
  EXPECT_LE(*r.max_violation, 0.0);
  EXPECT_GT(*r.max_violation, -1e-4);  // the search does reach the bound

  // lipschitz.linear with γ_h = 2ρ_max: sup of the violation is 0, attained at p = q.
  const ClaimResult lin = falsify(make_claim(ClaimId::lipschitz_linear, bundled("thesis-4.4")), small());
  EXPECT_EQ(lin.verdict, Verdict::no_violation_found);
  ASSERT_TRUE(lin.max_violation.has_value());
  EXPECT_GT(*lin.max_violation, -1e-6);
  ASSERT_TRUE(lin.tightest_gamma_h.has_value());
  EXPECT_NEAR(lin.tightest_gamma_h->tightest, 16.0, 0.01);  // → 2ρ_max as the separation shrinks
  EXPECT_FALSE(lin.tightest_gamma_h->grows_without_bound);

  // thm5.inclusion exactly at M(2γ_h − 1) = 4R: true with the worst case on the bound.
  ParameterSet edge = bundled("thesis-4.4");
  edge.gamma_h = 2.5;
  edge.iss_M = 0.5;
  const ClaimResult inc = falsify(make_claim(ClaimId::thm5_inclusion, edge), small());
  EXPECT_EQ(inc.verdict, Verdict::no_violation_found);
  ASSERT_TRUE(inc.max_violation.has_value());
  EXPECT_GT(*inc.max_violation, -1e-4);
  edge.iss_M = 0.45;  // just below: false
  expect_exact_counterexample(falsify(make_claim(ClaimId::thm5_inclusion, edge), small()));
}

TEST(Falsifier, SquaredLipschitzFormIsFalseWithNoFiniteConstant) {
  const ClaimResult r = falsify(make_claim(ClaimId::lipschitz_squared, bundled("thesis-4.4")), small(8000));
  expect_exact_counterexample(r);
  // Sup over |p| = 8 radial: 2ρε − ε² − 16ε² at ε = ρ/17 gives ρ²/17.
  EXPECT_NEAR(*r.max_violation, 64.0 / 17.0, 1e-6);
  ASSERT_TRUE(r.tightest_gamma_h.has_value());
  EXPECT_TRUE(r.tightest_gamma_h->grows_without_bound);
}

// ---- planted false claims: true claims with a term removed, a sign flipped, a margin shrunk ----
Claim planted(ClaimId id, const ParameterSet& ps, void (*mutate)(ClaimConstants<double>&)) {
  Claim c = make_claim(id, ps);
  mutate(c.constants);
  return c;
}

TEST(Falsifier, FalsifiesPlantedFalseClaims) {
  for (const char* set : {"example1", "thesis-4.4"}) {
    const ParameterSet ps = bundled(set);
    SCOPED_TRACE(set);
    // Proposition 2 without its γk_b term (the condition sees k_b = 0; inputs still range up to k_b).
    expect_exact_counterexample(falsify(
        planted(ClaimId::prop2_boundary, ps, [](ClaimConstants<double>& k) { k.condition.kb = 0.0; }), small()));
    // Proposition 1 without its γk_b term.
    expect_exact_counterexample(falsify(
        planted(ClaimId::prop1_boundary, ps, [](ClaimConstants<double>& k) { k.condition.kb = 0.0; }), small()));
    // Proposition 2 with the sign of γ flipped: −4Rγ + γ² and −γk_b.
    expect_exact_counterexample(falsify(
        planted(ClaimId::prop2_boundary, ps, [](ClaimConstants<double>& k) { k.condition.gamma = -k.condition.gamma; }),
        small()));
    // Proposition 2 with the margin shrunk: the condition uses γ/2, the error ball keeps γ.
    expect_exact_counterexample(falsify(
        planted(ClaimId::prop2_boundary, ps, [](ClaimConstants<double>& k) { k.condition.gamma *= 0.5; }), small()));
    // Proposition 1 everywhere with the margin shrunk.
    expect_exact_counterexample(falsify(
        planted(ClaimId::prop1_everywhere, ps, [](ClaimConstants<double>& k) { k.condition.gamma *= 0.5; }), small()));
  }
}

TEST(Falsifier, AtLeastAsGoodAsRandomSampling) {
  // An oracle that knows nothing about the claims: uniform samples of the coordinate box.
  const ParameterSet ps = bundled("thesis-4.4");
  for (ClaimId id : {ClaimId::cor1_boundary, ClaimId::prop2_everywhere, ClaimId::thm5_everywhere,
                     ClaimId::thm6_everywhere, ClaimId::thm5_inclusion}) {
    const Claim claim = make_claim(id, ps);
    Rng rng(11);
    double sampled = -std::numeric_limits<double>::infinity();
    std::vector<double> x(claim.variables.size());
    for (int k = 0; k < 200000; ++k) {
      for (std::size_t i = 0; i < x.size(); ++i) x[i] = rng.uniform(claim.variables[i].lo, claim.variables[i].hi);
      const ClaimValues<double> v = evaluate(claim, x);
      bool ok = true;
      for (int h = 0; h < v.num_hypotheses && ok; ++h)
        ok = v.hypotheses[static_cast<std::size_t>(h)].by_construction ||
             v.hypotheses[static_cast<std::size_t>(h)].lhs <= v.hypotheses[static_cast<std::size_t>(h)].rhs;
      if (ok) sampled = std::max(sampled, v.violation());
    }
    const ClaimResult r = falsify(claim, small());
    ASSERT_TRUE(r.max_violation.has_value()) << claim_name(id);
    EXPECT_GE(*r.max_violation, sampled - 1e-9) << claim_name(id);
  }
}

TEST(Falsifier, SameSeedSameResultForAnyThreadCount) {
  const ParameterSet ps = bundled("example1");
  const std::vector<ClaimId> ids{ClaimId::cor1_boundary, ClaimId::prop2_everywhere, ClaimId::thm6_boundary,
                                 ClaimId::thm6_markov};
  FalsifierOptions o = small(3000);
  o.threads = 1;
  const auto a = falsify_claims(ps, ids, o);
  o.threads = 2;
  const auto b = falsify_claims(ps, ids, o);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].verdict, b[k].verdict);
    EXPECT_EQ(a[k].max_violation, b[k].max_violation);
    EXPECT_EQ(a[k].evaluations, b[k].evaluations);
    ASSERT_EQ(a[k].witness.size(), b[k].witness.size());
    for (std::size_t i = 0; i < a[k].witness.size(); ++i) EXPECT_EQ(a[k].witness[i].approx, b[k].witness[i].approx);
  }
  // A claim alone gets the same derived seed, hence the same result, as within the full list.
  const ClaimResult alone = falsify(make_claim(ClaimId::prop2_everywhere, ps), small(3000));
  EXPECT_EQ(alone.max_violation, a[1].max_violation);
  // The seed is derived per claim and robot (recorded in the result).
  EXPECT_EQ(a[0].seed, claim_seed(7, ClaimId::cor1_boundary, 1));
  EXPECT_NE(claim_seed(7, ClaimId::cor1_boundary, 1), claim_seed(8, ClaimId::cor1_boundary, 1));
  EXPECT_NE(claim_seed(7, ClaimId::cor1_boundary, 1), claim_seed(7, ClaimId::cor1_boundary, 2));
}

TEST(Falsifier, RespectsTheBudget) {
  const ParameterSet ps = bundled("thesis-4.4");
  for (long budget : {500L, 3000L}) {
    const ClaimResult r = falsify(make_claim(ClaimId::prop2_everywhere, ps), small(budget));
    EXPECT_LE(r.evaluations, budget + 50) << budget;  // a few feasibility checks outside the optimizers
    EXPECT_GT(r.evaluations, budget / 2);
  }
}

TEST(Falsifier, StopsAtTheFirstExactCounterexample) {
  const Claim claim = make_claim(ClaimId::cor1_boundary, bundled("example1"));
  FalsifierOptions o = small(20000);
  o.stop_at_first_counterexample = true;
  const ClaimResult r = falsify(claim, o);
  expect_exact_counterexample(r);
  EXPECT_LT(r.evaluations, 5000);
}

TEST(Falsifier, MarkovStepIsNotFalsified) {
  for (const char* set : {"example1", "thesis-5.2"}) {
    const ClaimResult r = falsify(make_claim(ClaimId::thm6_markov, bundled(set)), small());
    EXPECT_EQ(r.verdict, Verdict::no_violation_found) << set;
    ASSERT_TRUE(r.markov.has_value());
    EXPECT_LT(r.markov->worst_case.sup, r.markov->eta_half);
    EXPECT_LT(*r.max_violation, 0.0);
  }
}

// The time budget is a safety net: a generous one changes nothing (the evaluation budget decides), a
// short one stops a huge search in about its time, says so, and never falsifies without an exactly
// re-checked witness.
TEST(Falsifier, TimeBudgetIsASafetyNetNotAVerdict) {
  const ParameterSet ps = bundled("thesis-4.4");
  const std::vector<ClaimId> ids{ClaimId::cor1_boundary, ClaimId::prop2_everywhere, ClaimId::lipschitz_linear};
  FalsifierOptions o = small(3000);
  o.threads = 2;
  const auto none = falsify_claims(ps, ids, o);
  o.deadline = Deadline::after(3600.0);
  const auto generous = falsify_claims(ps, ids, o);
  for (std::size_t k = 0; k < none.size(); ++k) {
    EXPECT_EQ(none[k].stopped_by, kStoppedByEvaluations);
    EXPECT_EQ(generous[k].stopped_by, kStoppedByEvaluations);
    EXPECT_EQ(generous[k].verdict, none[k].verdict);
    EXPECT_EQ(generous[k].max_violation, none[k].max_violation);
    EXPECT_EQ(generous[k].evaluations, none[k].evaluations);
  }
  o.budget = 100'000'000;
  const auto t0 = std::chrono::steady_clock::now();
  o.deadline = Deadline::after(0.5);
  const auto cut = falsify_claims(ps, ids, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 10.0) << "the deadline must stop a search of 10^8 evaluations";
  for (const ClaimResult& r : cut) {
    EXPECT_EQ(r.stopped_by, kStoppedByTime) << claim_name(r.id);
    EXPECT_LT(r.evaluations, o.budget);
    if (r.verdict == Verdict::falsified) {  // only with a witness that passed the exact re-check
      ASSERT_TRUE(r.exact.has_value());
      EXPECT_TRUE(r.exact->counterexample());
      EXPECT_TRUE(evaluate_exactly(make_claim(r.id, ps), r.witness).counterexample());
    }
  }
  // A deadline already past: nothing is searched, nothing is falsified.
  o.deadline = Deadline::after(1e-9);
  const ClaimResult late = falsify(make_claim(ClaimId::cor1_boundary, bundled("example1")), o);
  EXPECT_EQ(late.verdict, Verdict::no_violation_found);
  EXPECT_EQ(late.stopped_by, kStoppedByTime);
  EXPECT_LE(late.evaluations, 64);
}

}  // namespace

TEST(Falsifier, AStopFlagSetBeforehandStartsNoClaim) {
  const ParameterSet ps = bundled("thesis-4.4");
  const std::vector<ClaimId> ids{ClaimId::cor1_boundary, ClaimId::prop2_boundary};
  std::atomic<bool> stop{true};
  FalsifierOptions o = small(2000);
  o.threads = 2;
  o.stop = &stop;
  for (const ClaimResult& r : falsify_claims(ps, ids, o)) EXPECT_EQ(r.evaluations, 0);
  stop = false;  // unset again: the claims are searched
  for (const ClaimResult& r : falsify_claims(ps, ids, o)) EXPECT_GT(r.evaluations, 0);
}
namespace {
using namespace relsafe;
using namespace relsafe::verify;
using relsafe::testing::bundled;

TEST(Falsifier, Thm5DecreaseFailsExactlyWhenTheBoundDecaysFasterThanAlphaM) {
  // Remark 3's set: Mdot = -(alpha + 1) M < -alpha M. The printed condition (4.12) does not give
  // dH/dt >= -2 alpha H; the condition the proof needs (thm5_decay) does, with no margin (never falsified).
  const ParameterSet decay = bundled("thesis-remark3");
  ASSERT_LT(decay.iss_Mdot, -decay.alpha * decay.iss_M);
  expect_exact_counterexample(falsify(make_claim(ClaimId::thm5_decrease, decay), small()));
  const ClaimResult fixed = falsify(make_claim(ClaimId::thm5_decay_decrease, decay), small());
  EXPECT_EQ(fixed.verdict, Verdict::no_violation_found) << fixed.note;
  // Mdot = 0 (the other bundled sets) and Mdot = -alpha M exactly: the printed condition suffices.
  for (const double mdot_over_alpha_m : {0.0, -1.0}) {
    ParameterSet ps = bundled("thesis-4.4");
    ps.iss_M = 0.125;
    ps.iss_Mdot = mdot_over_alpha_m * ps.alpha * ps.iss_M;  // exact in binary: alpha = 1/2, M = 1/8
    const ClaimResult r = falsify(make_claim(ClaimId::thm5_decrease, ps), small());
    EXPECT_EQ(r.verdict, Verdict::no_violation_found) << mdot_over_alpha_m << ": " << r.note;
  }
  ParameterSet just_faster = bundled("thesis-4.4");
  just_faster.iss_M = 0.125;
  just_faster.iss_Mdot = -0.0625 * (1.0 + 1e-3);
  expect_exact_counterexample(falsify(make_claim(ClaimId::thm5_decrease, just_faster), small()));
}

TEST(Falsifier, InclusionOverRemark3DecayFailsAtTheReportedTime) {
  // M(t) = 0.1 exp(-1.5 t) on the Remark 3 set: the inclusion (4.11) first fails when M(t) < 4R/(2 gamma_h - 1)
  // = 2/31, at t = ln(3.1/2)/1.5; the falsifier agrees on either side of that time.
  const ParameterSet ps = bundled("thesis-remark3");
  const std::optional<InclusionOverDecay> d = thm5_inclusion_over_decay(ps);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(d->lambda, ps.alpha + 1.0, 1e-12);
  EXPECT_NEAR(d->M_threshold, 4.0 * ps.R / (4.0 * ps.rho_max - 1.0), 1e-15);
  EXPECT_NEAR(d->failure_time, std::log(3.1 / 2.0) / 1.5, 1e-12);
  EXPECT_NEAR(d->failure_time, 0.29217, 1e-5);
  for (const double factor : {0.99, 1.01}) {
    ParameterSet at = ps;
    at.iss_M = ps.iss_M * std::exp(-d->lambda * factor * d->failure_time);
    const ClaimResult r = falsify(make_claim(ClaimId::thm5_inclusion, at), small());
    if (factor < 1.0) EXPECT_EQ(r.verdict, Verdict::no_violation_found) << "M(t) = " << at.iss_M;
    else expect_exact_counterexample(r);
  }
  EXPECT_FALSE(thm5_inclusion_over_decay(bundled("thesis-4.4")).has_value());  // Mdot = 0: no decay
}

}  // namespace
