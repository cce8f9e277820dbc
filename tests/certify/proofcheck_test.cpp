// The proof checker's scalar (certify/check, rational_interval.hpp): outward dyadic rounding, every operation
// encloses the exact result for every pair of points of its operands, square roots bounded by squaring, and
// the claims' templated functions evaluated on a box enclose their exact values at every point of it.
#include "relsafe/proofcheck/rational_interval.hpp"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include "exact_scalars.hpp"
#include "relsafe/testing/bundled.hpp"
#include "relsafe/verify/claims.hpp"

namespace relsafe::proofcheck {
namespace {

/// A dyadic rational k / 2^s, as the prover's doubles are.
rc::Gen<mpq_class> dyadic() {
  return rc::gen::map(rc::gen::pair(rc::gen::inRange<long>(-2'000'000, 2'000'000), rc::gen::inRange<int>(0, 24)),
                      [](const std::pair<long, int>& ks) {
                        mpq_class q(ks.first);
                        q.get_den() <<= static_cast<mp_bitcnt_t>(ks.second);
                        q.canonicalize();
                        return q;
                      });
}

bool encloses(const RationalInterval& x, const mpq_class& v) { return x.lo() <= v && v <= x.hi(); }

/// An interval from two draws, and a point of it (t ∈ [0, 1] of the way from lo to hi).
struct Drawn {
  RationalInterval x;
  mpq_class point;
};
rc::Gen<Drawn> drawn() {
  return rc::gen::map(rc::gen::tuple(dyadic(), dyadic(), rc::gen::inRange(0, 65)), [](const std::tuple<mpq_class, mpq_class, int>& t) {
    const auto& [a, b, k] = t;
    const mpq_class lo = std::min(a, b), hi = std::max(a, b);
    return Drawn{RationalInterval(lo, hi), mpq_class(lo + (hi - lo) * k / 64)};
  });
}

TEST(RoundDyadic, BracketsTheValueWithBoundedBits) {
  const mpq_class third(1, 3);
  const mpq_class lo = round_dyadic(third, 53, false), hi = round_dyadic(third, 53, true);
  EXPECT_LT(lo, third);
  EXPECT_GT(hi, third);
  EXPECT_EQ(lo, mpq_class(1.0 / 3.0));  // 53 bits down from 1/3: the double nearest below, which 1.0/3.0 is
  EXPECT_LE(mpz_sizeinbase(hi.get_num().get_mpz_t(), 2), 53U);
  EXPECT_EQ(round_dyadic(mpq_class(3, 4), 53, true), mpq_class(3, 4));  // exact stays exact
  EXPECT_EQ(round_dyadic(mpq_class(-1, 3), 53, true), -lo);              // rounding up a negative goes towards 0
}

RC_GTEST_PROP(RationalInterval, EveryOperationEnclosesItsPointwiseResults, ()) {
  const Drawn a = *drawn(), b = *drawn();
  RC_ASSERT(encloses(a.x + b.x, mpq_class(a.point + b.point)));
  RC_ASSERT(encloses(a.x - b.x, mpq_class(a.point - b.point)));
  RC_ASSERT(encloses(a.x * b.x, mpq_class(a.point * b.point)));
  RC_ASSERT(encloses(a.x * a.x, mpq_class(a.point * a.point)));
  RC_ASSERT((a.x * a.x).lo() >= 0);
  RC_ASSERT(encloses(-a.x, mpq_class(-a.point)));
  RC_ASSERT(encloses(rational_max(a.x, b.x), std::max(a.point, b.point)));
  if (b.x.lo() > 0 || b.x.hi() < 0) RC_ASSERT(encloses(a.x / b.x, mpq_class(a.point / b.point)));
}

RC_GTEST_PROP(RationalInterval, SquareRootBoundsContainTheRootAndAreTight, ()) {
  const mpq_class q = abs(*dyadic());
  const mpq_class lo = sqrt_lower(q, kPrecisionBits), hi = sqrt_upper(q, kPrecisionBits);
  RC_ASSERT(lo * lo <= q);
  RC_ASSERT(q <= hi * hi);
  RC_ASSERT(hi - lo <= (hi + 1) / mpq_class(mpz_class(1) << 80));
  const RationalInterval r = rational_sqrt(RationalInterval(q));
  RC_ASSERT(r.lo() * r.lo() <= q && q <= r.hi() * r.hi());
}

TEST(RationalInterval, ComparisonsDecideOnlyWhatHoldsOnTheWholeInterval) {
  const RationalInterval a(mpq_class(0), mpq_class(1)), b(mpq_class(2), mpq_class(3)), touch(mpq_class(1), mpq_class(2));
  EXPECT_TRUE(b > a);
  EXPECT_FALSE(a > b);
  EXPECT_TRUE(touch >= a);  // touching at one value: either branch encloses the function there
  EXPECT_THROW((void)(touch > RationalInterval(mpq_class(3, 2))), UndecidedComparison);
  EXPECT_THROW((void)(a / a), std::domain_error);
}

/// The claims without square roots evaluated on a box in RationalInterval enclose the exact values (CGAL's
/// Gmpq, verify's exact re-check type) at points of the box: every hypothesis's slack and the violation.
RC_GTEST_PROP(RationalInterval, ClaimFunctionsOnABoxEncloseTheExactValuesAtItsPoints, ()) {
  const ParameterSet ps = testing::bundled("thesis-4.4");
  const verify::ClaimId id = *rc::gen::element(verify::ClaimId::thm5_inclusion, verify::ClaimId::prop2_boundary,
                                               verify::ClaimId::thm5_everywhere, verify::ClaimId::thm6_everywhere,
                                               verify::ClaimId::thm5_decrease, verify::ClaimId::cor1_sampled);
  const verify::Claim claim = verify::make_claim(id, ps, 1);
  const std::size_t n = claim.variables.size();
  std::vector<RationalInterval> box;
  std::vector<verify::Rational> point;
  for (std::size_t i = 0; i < n; ++i) {
    const mpq_class lo(claim.variables[i].lo), width(claim.variables[i].hi - claim.variables[i].lo);
    const int a = *rc::gen::inRange(0, 1024), w = *rc::gen::inRange(1, 64), t = *rc::gen::inRange(0, 65);
    const mpq_class from = lo + width * a / 1088, to = from + width * w / 1088;
    box.emplace_back(from, to);
    point.emplace_back(mpq_class(from + (to - from) * t / 64).get_mpq_t());
  }
  const auto ki = claim.constants.cast<RationalInterval>();
  const auto kq = claim.constants.cast<verify::Rational>();
  const verify::ClaimValues<RationalInterval> on_box = verify::evaluate_claim(id, ki, claim.options, box.data());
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
