// exact.hpp: the exact re-check. Example 1's literal instance is an exact counterexample; the circle
// chart puts rational points exactly on ‖p‖ = 2R; a worst case on the bound is exactly 0, never a
// counterexample, even where double rounding says "violated"; simplest rationals; two-point laws.
#include "relsafe/verify/exact.hpp"
#include "relsafe/verify/exact_rational.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "relsafe/testing/generators.hpp"
#include "relsafe/testing/bundled.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::verify;

using relsafe::testing::bundled;

TEST(ExactNumber, RatiosAreNormalized) {
  const ExactNumber a = ExactNumber::ratio(6, -4);
  EXPECT_EQ(a.num, -3);
  EXPECT_EQ(a.den, 2);
  EXPECT_EQ(to_string(a), "-3/2");
  EXPECT_EQ(to_string(ExactNumber::ratio(4, 2)), "2");
  EXPECT_EQ(to_string(ExactNumber::of_double(0.1)), "0.1");  // shortest decimal of the double
  EXPECT_THROW(ExactNumber::ratio(1, 0), std::invalid_argument);
}

TEST(SimplestRational, KnownIntervals) {
  auto s = [](double lo, double hi) { return to_string(simplest_rational_between(lo, hi)); };
  EXPECT_EQ(s(0.3, 0.4), "1/3");
  EXPECT_EQ(s(-0.6, -0.4), "-1/2");
  EXPECT_EQ(s(2.5, 3.5), "3");
  EXPECT_EQ(s(-1.0, 1.0), "0");
  EXPECT_EQ(s(0.14, 0.1429), "1/7");
  // A single double is its own simplest rational (0.1 as a double is not 1/10).
  const ExactNumber x = simplest_rational_between(0.1, 0.1);
  EXPECT_EQ(x.approx, 0.1);
  EXPECT_NE(x.den, 10);
}

RC_GTEST_PROP(SimplestRational, LiesInTheIntervalWithTheSmallestDenominator, ()) {
  const double lo = *relsafe::testing::real_in(-5.0, 5.0);
  const double hi = lo + *relsafe::testing::real_in(1e-4, 0.5);
  const ExactNumber q = simplest_rational_between(lo, hi);
  RC_ASSERT(q.is_ratio());
  RC_ASSERT(static_cast<double>(q.num) >= lo * q.den - 1e-9 && static_cast<double>(q.num) <= hi * q.den + 1e-9);
  for (std::int64_t d = 1; d < q.den; ++d)  // no fraction with a smaller denominator in [lo, hi]
    RC_ASSERT(std::ceil(lo * static_cast<double>(d) - 1e-12) > std::floor(hi * static_cast<double>(d) + 1e-12));
}

TEST(ExactCheck, Example1LiterallyIsAnExactCounterexample) {
  // §4.1: R = 1/2, α = 2, w = 1/2; estimate p̂ = (2, 0), truth p = (1, 0), v = (1, 0).
  const Claim claim = make_claim(ClaimId::cor1_boundary, bundled("example1"));
  const std::vector<double> x{0.0 /* c: p = (1, 0) */, -1.0, 0.0 /* e = p − p̂ */, 1.0, 0.0 /* v */};
  const ExactEvaluation ev = evaluate_exactly(claim, x);
  EXPECT_TRUE(ev.hypotheses_hold);
  EXPECT_TRUE(ev.counterexample());
  EXPECT_EQ(ev.violation_exact, "1");
  EXPECT_EQ(ev.quantities[0].second, "(2, 0)");  // p_hat
  EXPECT_EQ(ev.quantities[2].second, "(1, 0)");  // p
  // Corollary 1 at the estimate: p̂ᵀv = 2 ≤ wα(‖p̂‖² − 4R²) = 3.
  EXPECT_EQ(ev.hypotheses.back().lhs, "2");
  EXPECT_EQ(ev.hypotheses.back().rhs, "3");
  EXPECT_FALSE(ev.algebraic);
  // Proposition 1 and 2 at the same estimate with γ = k_b = 1 give [1 0]v ≤ −1/2 (the thesis's follow-up):
  // v = (1, 0) is not admitted, so the instance is no counterexample to them.
  for (ClaimId id : {ClaimId::prop1_boundary, ClaimId::prop2_boundary}) {
    const ExactEvaluation e2 = evaluate_exactly(make_claim(id, bundled("example1")), x);
    EXPECT_FALSE(e2.hypotheses_hold) << claim_name(id);
    EXPECT_FALSE(e2.hypotheses.back().holds);
    EXPECT_EQ(e2.hypotheses.back().lhs_approx, 2.0);  // 2·[1 0]v ≤ −1
    EXPECT_EQ(e2.hypotheses.back().rhs_approx, -1.0);
  }
  EXPECT_EQ(evaluate_exactly(make_claim(ClaimId::prop2_boundary, bundled("example1")), x).hypotheses.back().rhs, "-1");
}

TEST(ExactCheck, RationalChartCoordinatesAreExactlyOnTheCircle) {
  const Claim claim = make_claim(ClaimId::cor1_boundary, bundled("thesis-4.4"));
  for (const ExactNumber& c : {ExactNumber::ratio(1, 7), ExactNumber::ratio(-5, 3), ExactNumber::ratio(2, 1),
                               ExactNumber::ratio(-2, 1), ExactNumber::ratio(1, 1), ExactNumber::ratio(-1, 1),
                               ExactNumber::of_double(0.123456789), ExactNumber::of_double(-1.987654321)}) {
    const std::vector<ExactNumber> x{c, ExactNumber::of_double(0.0), ExactNumber::of_double(0.0),
                                     ExactNumber::of_double(0.0), ExactNumber::of_double(0.0)};
    const ExactEvaluation ev = evaluate_exactly(claim, x);
    ASSERT_TRUE(ev.hypotheses[0].by_construction);
    EXPECT_TRUE(ev.hypotheses[0].holds) << to_string(c);  // ‖p‖² = 4R² exactly
    EXPECT_EQ(ev.hypotheses[0].lhs, ev.hypotheses[0].rhs);
  }
}

TEST(ExactCheck, RoundingCannotManufactureAViolation) {
  // lipschitz.linear with γ_h = 2ρ: on the radial line at |p| = ρ the violation is exactly −ε² < 0,
  // while double evaluation of |h(p) − h(q)| − γ_h|p − q| is dominated by rounding.
  const Claim claim = make_claim(ClaimId::lipschitz_linear, bundled("thesis-4.4"));
  const double eps = std::ldexp(1.0, -30);
  const std::vector<double> x{8.0, 0.0, 8.0 - eps, 0.0};
  const ExactEvaluation ev = evaluate_exactly(claim, x);
  EXPECT_TRUE(ev.hypotheses_hold);
  EXPECT_FALSE(ev.violated);
  EXPECT_TRUE(ev.algebraic);  // √ of ‖p − q‖²
  EXPECT_NEAR(ev.violation, -eps * eps, 1e-30);
  // At p = q the violation is exactly 0: on the bound, not a counterexample.
  const ExactEvaluation zero = evaluate_exactly(claim, std::vector<double>{3.0, 1.0, 3.0, 1.0});
  EXPECT_FALSE(zero.counterexample());
  EXPECT_EQ(zero.violation, 0.0);
}

TEST(ExactCheck, AlgebraicClaimsDecideSignsExactly) {
  // prop1 needs ‖p̂‖ = √2 here; the sides are printed as decimals but compared exactly.
  const Claim claim = make_claim(ClaimId::prop1_everywhere, bundled("example1"));
  const ExactEvaluation ev = evaluate_exactly(claim, std::vector<double>{1.0, 1.0, 0.5, 0.0, -0.5, -0.5});
  EXPECT_TRUE(ev.algebraic);
  EXPECT_EQ(ev.hypotheses[4].lhs, "-1");         // p̂ᵀv, a rational: printed exactly
  EXPECT_EQ(ev.hypotheses[4].rhs.front(), '~');  // 1 − 2√2: printed as a decimal
  // b = wα(max{√2 − 1, 0}² − 1) − 1 = (3 − 2√2) − 2 = 1 − 2√2 ≈ −1.828; aᵀv = −1: not admitted.
  EXPECT_NEAR(ev.hypotheses[4].rhs_approx, 1.0 - 2.0 * std::sqrt(2.0), 1e-15);
  EXPECT_FALSE(ev.hypotheses[4].holds);
  EXPECT_FALSE(ev.hypotheses_hold);
}

TEST(ExactCheck, NonFiniteValuesThrowInsteadOfStoppingTheProcess) {
  // GMP's mpq_set_d raises SIGFPE on an infinity; the one conversion throws a clear error instead
  EXPECT_THROW(exact_rational(std::numeric_limits<double>::infinity()), std::domain_error);
  EXPECT_THROW(exact_rational(std::nan("")), std::domain_error);
  EXPECT_EQ(exact_rational(0.25), CGAL::Gmpq(1, 4));
  Claim claim = make_claim(ClaimId::cor1_boundary, bundled("thesis-4.4"));
  claim.constants.rho_max = std::numeric_limits<double>::infinity();  // a set built in code, past validation
  EXPECT_THROW(evaluate_exactly(claim, std::vector<double>{0.0, 1.0, 0.0, 0.0, 0.0}), std::domain_error);
  EXPECT_THROW(simplest_rational_between(0.0, std::numeric_limits<double>::infinity()), std::domain_error);
}

TEST(ExactCheck, OutOfDomainCoordinatesFail) {
  const Claim claim = make_claim(ClaimId::cor1_boundary, bundled("thesis-4.4"));  // v ∈ [−0.5, 0.5]²
  const ExactEvaluation ev = evaluate_exactly(claim, std::vector<double>{0.0, 0.0, 0.0, 0.5000000000000001, 0.0});
  EXPECT_FALSE(ev.in_domain);
  EXPECT_FALSE(ev.hypotheses_hold);
}

TEST(ExactTwoPoint, MomentsMatchExactlyAndTheTailIsExact) {
  ConditionParams<double> c = bundled("example1").condition_params(0);
  // z* = (2/η)(k_b m1 + wα(m2 + 4R m1)) = 4·0.395 = 1.58; Γ₁(r) = r² + 3r.
  const ExactTwoPointTail t = exact_two_point_tail(c, 0.125, 0.02, 0.5, 0.25);
  ASSERT_TRUE(t.valid);
  // a = m1 − σ²/(b − m1) = 0.125 − 0.004375/0.375, q = (m1 − a)/(b − a).
  const double a = 0.125 - 0.004375 / 0.375;
  EXPECT_NEAR(t.a_approx, a, 1e-15);
  EXPECT_NEAR(t.q_approx, (0.125 - a) / (0.5 - a), 1e-15);
  EXPECT_NEAR(t.probability_approx, t.q_approx, 1e-15);  // Γ₁(0.5) = 1.75 > z*, Γ₁(a) < z*
  EXPECT_FALSE(t.exceeds_bound);
  // A planted, too strong bound (η/20 instead of η/2) is exceeded exactly.
  EXPECT_TRUE(exact_two_point_tail(c, 0.125, 0.02, 0.5, 0.025).exceeds_bound);
  EXPECT_FALSE(exact_two_point_tail(c, 0.125, 0.02, 0.1, 0.25).valid);  // b ≤ m1: no such law
}

}  // namespace
