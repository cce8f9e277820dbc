// The proof checker's scalar (certify/check, dyadic_interval.hpp): outward rounding of exact results to
// kPrecisionBits-bit dyadic endpoints, every operation encloses the exact (mpq) result for every pair of points of
// its operands, square roots bounded by checked integer roots, and the claims' templated functions evaluated on a
// box enclose their exact values at every point of it.
#include "relsafe/proofcheck/dyadic_interval.hpp"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include "exact_scalars.hpp"
#include "relsafe/testing/bundled.hpp"
#include "relsafe/verify/claims.hpp"

namespace relsafe::proofcheck {
namespace {

/// k·2^s, exactly.
mpq_class scaled(long k, int s) { return times_power_of_two(mpz_class(k), s); }

/// A dyadic rational k·2^s, with short or long mantissas over a wide range of magnitudes (so that sums of
/// far-apart numbers are drawn), or a rational with a small odd denominator (not dyadic: rounded outward on entry).
rc::Gen<mpq_class> number() {
  const auto dyadic = [](long k_max, int s_min, int s_max) {
    return rc::gen::map(rc::gen::pair(rc::gen::inRange<long>(-k_max, k_max), rc::gen::inRange<int>(s_min, s_max)),
                        [](const std::pair<long, int>& ks) { return scaled(ks.first, ks.second); });
  };
  return rc::gen::oneOf(
      dyadic(2'000'000, -24, 40), dyadic(1L << 62, -300, 300),
      rc::gen::map(rc::gen::pair(rc::gen::inRange<long>(-1000, 1000), rc::gen::element<long>(3, 5, 7, 10, 1001)),
                   [](const std::pair<long, long>& nd) { return mpq_class(nd.first, nd.second); }));
}

bool encloses(const DyadicInterval& x, const mpq_class& v) { return x.lo().to_mpq() <= v && v <= x.hi().to_mpq(); }

/// An interval around two draws, and a point of it (t ∈ [0, 1] of the way from lo to hi).
struct Drawn {
  DyadicInterval x;
  mpq_class point;
};
rc::Gen<Drawn> drawn() {
  return rc::gen::map(rc::gen::tuple(number(), number(), rc::gen::inRange(0, 65)),
                      [](const std::tuple<mpq_class, mpq_class, int>& t) {
                        const auto& [a, b, k] = t;
                        const mpq_class lo = std::min(a, b), hi = std::max(a, b);
                        return Drawn{DyadicInterval(lo, hi), mpq_class(lo + (hi - lo) * k / 64)};
                      });
}

/// |m| ≤ 2^kPrecisionBits: what every result's mantissa must satisfy.
bool within_precision(const Dyadic& x) {
  return mpz_sizeinbase(x.mantissa().get_mpz_t(), 2) <= static_cast<std::size_t>(kPrecisionBits) + 1;
}

/// down ≤ exact ≤ up, both with the precision's mantissa, and no further apart than two units of it.
void assert_brackets(const Dyadic& down, const mpq_class& exact, const Dyadic& up) {
  RC_ASSERT(down.to_mpq() <= exact);
  RC_ASSERT(exact <= up.to_mpq());
  RC_ASSERT(within_precision(down));
  RC_ASSERT(within_precision(up));
  const mpq_class unit = abs(exact) / mpq_class(mpz_class(1) << (kPrecisionBits - 2));
  RC_ASSERT(up.to_mpq() - down.to_mpq() <= unit);
}

TEST(Dyadic, RoundsARationalOutwardAndKeepsADyadicExact) {
  const mpq_class third(1, 3);
  const Dyadic lo = Dyadic::of(third, Round::down), hi = Dyadic::of(third, Round::up);
  EXPECT_LT(lo.to_mpq(), third);
  EXPECT_GT(hi.to_mpq(), third);
  EXPECT_EQ(hi.to_mpq() - lo.to_mpq(),
            mpq_class(mpz_class(1), mpz_class(1) << (kPrecisionBits + 1)));     // one unit at 2^−2
  EXPECT_EQ(Dyadic::of(mpq_class(3, 4), Round::up).to_mpq(), mpq_class(3, 4));  // exact stays exact
  EXPECT_EQ(Dyadic(0.1).to_mpq(), mpq_class(0.1));                              // a double, exactly
  EXPECT_EQ(Dyadic::of(mpq_class(-1, 3), Round::up).to_mpq(), -lo.to_mpq());    // rounding up a negative goes towards 0
  EXPECT_THROW(Dyadic(std::nan("")), std::invalid_argument);
}

RC_GTEST_PROP(Dyadic, EachOperationBracketsTheExactResultWithinTwoUnits, ()) {
  const mpq_class qa = *number(), qb = *number();
  const Dyadic a = Dyadic::of(qa, Round::down), b = Dyadic::of(qb, Round::up);
  const mpq_class ea = a.to_mpq(), eb = b.to_mpq();
  RC_ASSERT(compare(a, b) == (ea < eb ? -1 : (ea > eb ? 1 : 0)));
  assert_brackets(add(a, b, Round::down), mpq_class(ea + eb), add(a, b, Round::up));
  assert_brackets(mul(a, b, Round::down), mpq_class(ea * eb), mul(a, b, Round::up));
  if (b.sign() != 0) assert_brackets(div(a, b, Round::down), mpq_class(ea / eb), div(a, b, Round::up));
  if (a.sign() >= 0) {
    const Dyadic lo = sqrt(a, Round::down), hi = sqrt(a, Round::up);
    RC_ASSERT(mpq_class(lo.to_mpq() * lo.to_mpq()) <= ea);
    RC_ASSERT(ea <= mpq_class(hi.to_mpq() * hi.to_mpq()));
    RC_ASSERT(within_precision(lo) && within_precision(hi));
    RC_ASSERT(hi.to_mpq() - lo.to_mpq() <= mpq_class(hi.to_mpq()) / mpq_class(mpz_class(1) << (kPrecisionBits - 2)));
  }
}

RC_GTEST_PROP(DyadicInterval, EveryOperationEnclosesItsPointwiseResults, ()) {
  const Drawn a = *drawn(), b = *drawn();
  RC_ASSERT(encloses(a.x, a.point));
  RC_ASSERT(encloses(a.x + b.x, mpq_class(a.point + b.point)));
  RC_ASSERT(encloses(a.x - b.x, mpq_class(a.point - b.point)));
  RC_ASSERT(encloses(a.x * b.x, mpq_class(a.point * b.point)));
  RC_ASSERT(encloses(a.x * a.x, mpq_class(a.point * a.point)));
  RC_ASSERT((a.x * a.x).lo().sign() >= 0);
  RC_ASSERT(encloses(-a.x, mpq_class(-a.point)));
  RC_ASSERT(encloses(dyadic_max(a.x, b.x), std::max(a.point, b.point)));
  if (b.x.lo().sign() > 0 || b.x.hi().sign() < 0) RC_ASSERT(encloses(a.x / b.x, mpq_class(a.point / b.point)));
  if (sgn(a.point) >= 0) {
    const DyadicInterval r = dyadic_sqrt(a.x);
    const mpq_class lo = r.lo().to_mpq(), hi = r.hi().to_mpq();
    RC_ASSERT(lo * lo <= a.point && a.point <= hi * hi);
  }
}

TEST(DyadicInterval, ComparisonsDecideOnlyWhatHoldsOnTheWholeInterval) {
  const DyadicInterval a(mpq_class(0), mpq_class(1)), b(mpq_class(2), mpq_class(3)), touch(mpq_class(1), mpq_class(2));
  EXPECT_TRUE(b > a);
  EXPECT_FALSE(a > b);
  EXPECT_TRUE(touch >= a);  // touching at one value: either branch encloses the function there
  EXPECT_THROW((void)(touch > DyadicInterval(mpq_class(3, 2))), UndecidedComparison);
  EXPECT_THROW((void)(a / a), std::domain_error);
}

/// The claims without square roots evaluated on a box in DyadicInterval enclose the exact values (CGAL's
/// Gmpq, verify's exact re-check type) at points of the box: every hypothesis's slack and the violation.
RC_GTEST_PROP(DyadicInterval, ClaimFunctionsOnABoxEncloseTheExactValuesAtItsPoints, ()) {
  const ParameterSet ps = testing::bundled("thesis-4.4");
  const verify::ClaimId id = *rc::gen::element(verify::ClaimId::thm5_inclusion, verify::ClaimId::prop2_boundary,
                                               verify::ClaimId::thm5_everywhere, verify::ClaimId::thm6_everywhere,
                                               verify::ClaimId::thm5_decrease, verify::ClaimId::cor1_sampled);
  const verify::Claim claim = verify::make_claim(id, ps, 1);
  const std::size_t n = claim.variables.size();
  std::vector<DyadicInterval> box;
  std::vector<verify::Rational> point;
  for (std::size_t i = 0; i < n; ++i) {
    const mpq_class lo(claim.variables[i].lo), width(claim.variables[i].hi - claim.variables[i].lo);
    // Dyadic sub-boxes, as the prover's are (the claim's bounds are doubles).
    const int a = *rc::gen::inRange(0, 960), w = *rc::gen::inRange(1, 64), t = *rc::gen::inRange(0, 65);
    const mpq_class from = lo + width * a / 1024, to = from + width * w / 1024;
    box.emplace_back(from, to);
    point.emplace_back(mpq_class(from + (to - from) * t / 64).get_mpq_t());
  }
  const auto ki = claim.constants.cast<DyadicInterval>();
  const auto kq = claim.constants.cast<verify::Rational>();
  verify::ClaimValues<DyadicInterval> on_box;
  try {
    on_box = verify::evaluate_claim(id, ki, claim.options, box.data());
  } catch (const UndecidedComparison&) {
    RC_DISCARD("a branch of the formula is undecided on the box (the checker rejects such a leaf)");
  }
  const verify::ClaimValues<verify::Rational> at_point = verify::evaluate_claim(id, kq, claim.options, point.data());
  auto as_mpq = [](const verify::Rational& x) { return mpq_class(x.mpq()); };
  for (int h = 0; h < on_box.num_hypotheses; ++h) {
    const auto s = static_cast<std::size_t>(h);
    RC_ASSERT(encloses(on_box.hypotheses[s].lhs - on_box.hypotheses[s].rhs,
                       as_mpq(at_point.hypotheses[s].lhs - at_point.hypotheses[s].rhs)));
  }
  RC_ASSERT(encloses(on_box.violation(), as_mpq(at_point.violation())));
}

}  // namespace
}  // namespace relsafe::proofcheck
