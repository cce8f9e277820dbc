// The sound interval scalar (certify/interval.hpp): every operation encloses the exact result, the
// comparisons decide only what holds on the whole interval, and the templated core formulas accept it.
#include "relsafe/certify/interval.hpp"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <CGAL/Gmpq.h>

#include "relsafe/core/conditions.hpp"

namespace relsafe::certify {
namespace {

using Q = CGAL::Gmpq;

rc::Gen<double> finite_double() {
  return rc::gen::map(rc::gen::inRange<int>(-1000000, 1000000), [](int k) { return k / 997.0; });
}

bool encloses(const Interval& x, const Q& exact) { return Q(x.lo()) <= exact && exact <= Q(x.hi()); }

RC_GTEST_PROP(Interval, ArithmeticEnclosesTheExactRationalResult, ()) {
  const double a = *finite_double(), b = *finite_double();
  Interval sum, diff, prod, quot;
  {
    RoundingGuard guard;
    sum = Interval(a) + Interval(b);
    diff = Interval(a) - Interval(b);
    prod = Interval(a) * Interval(b);
    if (b != 0.0) quot = Interval(a) / Interval(b);
  }
  RC_ASSERT(encloses(sum, Q(a) + Q(b)));
  RC_ASSERT(encloses(diff, Q(a) - Q(b)));
  RC_ASSERT(encloses(prod, Q(a) * Q(b)));
  if (b != 0.0) RC_ASSERT(encloses(quot, Q(a) / Q(b)));
}

TEST(Interval, OneTenthPlusTwoTenthsIsEnclosedNotRounded) {
  Interval s;
  {
    RoundingGuard guard;
    s = Interval(0.1) + Interval(0.2);
  }
  EXPECT_TRUE(encloses(s, Q(0.1) + Q(0.2)));
  EXPECT_LT(s.lo(), s.hi());  // the exact sum of the two doubles is not a double
}

TEST(Interval, SquareOfOneObjectIsNonnegative) {
  RoundingGuard guard;
  const Interval x(-1.0, 2.0);
  const Interval sq = x * x;
  const Interval y = x;
  const Interval prod = x * y;  // two objects: the product of independent copies
  EXPECT_EQ(sq.lo(), 0.0);
  EXPECT_EQ(sq.hi(), 4.0);
  EXPECT_EQ(prod.lo(), -2.0);
}

TEST(Interval, ComparisonsDecideOnlyWhatHoldsOnTheWholeInterval) {
  EXPECT_TRUE(Interval(2.0, 3.0) > Interval(1.0));
  EXPECT_FALSE(Interval(-1.0, 1.0) > Interval(1.0));  // touching from below: ≤ everywhere
  EXPECT_TRUE(Interval(1.0, 1.5) > Interval(1.0));    // touching from above: the branches agree at 1
  EXPECT_THROW((void)(Interval(0.5, 1.5) > Interval(1.0)), UndecidedBranch);
  EXPECT_TRUE(Interval(-2.0, -1.0) < Interval(-1.0));
  EXPECT_FALSE(Interval(-1.0, 1.0) < Interval(-1.0));
}

TEST(Interval, MaxAndSqrtEnclose) {
  RoundingGuard guard;
  const Interval m = interval_max(Interval(-1.0, 2.0), Interval(0.0, 1.0));
  EXPECT_EQ(m.lo(), 0.0);
  EXPECT_EQ(m.hi(), 2.0);
  const Interval r = interval_sqrt(Interval(2.0));
  EXPECT_LE(r.lo() * r.lo(), 2.0);
  EXPECT_GE(r.hi(), 1.4142135623730951);
  EXPECT_LT(r.hi() - r.lo(), 1e-15);
}

RC_GTEST_PROP(Interval, CoreHalfPlaneEnclosesTheDoubleOneOnABox, ()) {
  // Proposition 2's half-plane (conditions.hpp), templated once, evaluated in double at a point and in
  // intervals on a box around it.
  ConditionParams<double> c{};
  c.R = 0.5;
  c.alpha = 0.5;
  c.w = 0.5;
  c.gamma = 0.3;
  c.kb = 0.7072;
  const double x = *rc::gen::inRange(-8000, 8000) / 1000.0, y = *rc::gen::inRange(-8000, 8000) / 1000.0;
  const double r = *rc::gen::inRange(0, 1000) / 10000.0;
  const auto hd = prop2_halfplane<double>(Vec2(x, y), c);
  HalfPlane<Interval> hi;
  {
    RoundingGuard guard;
    hi = prop2_halfplane<Interval>(Vec2T<Interval>(Interval(x - r, x + r), Interval(y - r, y + r)), c.cast<Interval>());
  }
  const double tol = 1e-12 * (1 + std::abs(hd.b));
  RC_ASSERT(hi.b.lo() - tol <= hd.b);
  RC_ASSERT(hd.b <= hi.b.hi() + tol);
}

}  // namespace
}  // namespace relsafe::certify
