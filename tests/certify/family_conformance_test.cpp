// One conformance battery for every condition family (conditions.hpp), stamped over each scalar type the
// formulas are evaluated in: double (filter, simulator, falsifier), the sound interval (prover) and the
// exact numbers (witness re-check: rationals, and algebraic numbers where a square root is taken).
// The families are written once, templated on the scalar; these properties say that every instantiation
// computes the same thing and that the families relate to each other as the thesis says:
//  - a(p̂) = p̂: every family constrains the velocity along the estimate (a half-plane in v);
//  - each instantiation is faithful to the double one (the interval encloses it, the exact value is
//    within rounding of it);
//  - with non-negative error terms, every estimation-aware family is at most as permissive as
//    Corollary 1 (b_F ≤ b_cor1), and more error is never more permissive (b is non-increasing in γ,
//    M, m1, m2);
//  - with zero error terms each family is Corollary 1 exactly;
//  - on a box of estimates, the interval evaluation encloses the double value at every point of the box.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "exact_scalars.hpp"
#include "relsafe/certify/interval.hpp"
#include "relsafe/core/conditions.hpp"
#include "relsafe/testing/generators.hpp"

namespace relsafe {
namespace {

using certify::Interval;
using certify::RoundingGuard;
using verify::Algebraic;
using verify::Rational;
namespace gen = relsafe::testing;

const std::vector<Family> kFamilies{Family::cor1, Family::prop1, Family::prop2,
                                    Family::thm5, Family::thm6,  Family::thm5_decay};

/// How a conformance check reads a value of scalar T: as an enclosure [lo, hi] of the real number it
/// stands for (a point for double and the exact types), and whether T decides order exactly.
template <class T>
struct Reading;
template <>
struct Reading<double> {
  static constexpr const char* name = "double";
  static constexpr bool exact = false;
  static double lo(double x) { return x; }
  static double hi(double x) { return x; }
};
template <>
struct Reading<Interval> {
  static constexpr const char* name = "interval";
  static constexpr bool exact = false;
  static double lo(const Interval& x) { return x.lo(); }
  static double hi(const Interval& x) { return x.hi(); }
};
template <>
struct Reading<Rational> {
  static constexpr const char* name = "rational";
  static constexpr bool exact = true;
  static double lo(const Rational& x) { return CGAL::to_double(x); }
  static double hi(const Rational& x) { return CGAL::to_double(x); }
};
template <>
struct Reading<Algebraic> {
  static constexpr const char* name = "algebraic";
  static constexpr bool exact = true;
  static double lo(const Algebraic& x) { return x.doubleValue(); }
  static double hi(const Algebraic& x) { return x.doubleValue(); }
};

/// Rationals have no square root: Proposition 1 (‖p̂‖) is checked in the algebraic numbers instead.
template <class T>
bool evaluates(Family f) {
  return !(std::is_same_v<T, Rational> && f == Family::prop1);
}

/// The family's half-plane in T at a double estimate and double constants. Interval arithmetic runs under
/// its rounding guard; the guard is released before the caller compares with doubles.
template <class T>
HalfPlane<T> halfplane_in(Family f, const Vec2& p_hat, const ConditionParams<double>& c) {
  if constexpr (std::is_same_v<T, Interval>) {
    const RoundingGuard guard;
    return family_halfplane<T>(f, Vec2T<T>(T(p_hat(0)), T(p_hat(1))), c.cast<T>());
  } else {
    return family_halfplane<T>(f, Vec2T<T>(T(p_hat(0)), T(p_hat(1))), c.cast<T>());
  }
}

/// b_F(x) ≤ b_G(y) as T decides it: exactly for the exact types and double (rounding is monotone and every
/// difference checked here is of the error terms' sign), "not certainly greater" for intervals.
template <class T>
bool no_more_permissive(const T& b_f, const T& b_g) {
  if constexpr (std::is_same_v<T, Interval>) {
    return !certainly_gt(b_f, b_g);
  } else {
    return !(b_g < b_f);
  }
}

/// Random constants with non-negative error terms (Ṁ ≥ 0, so that Theorem 5's margin is non-negative).
rc::Gen<ConditionParams<double>> constants_with_nonnegative_errors() {
  return rc::gen::map(gen::condition_params(), [](ConditionParams<double> c) {
    c.Mdot = std::abs(c.Mdot);
    return c;
  });
}

/// The same constants with the family's error terms scaled by s ≥ 0 (s = 0: no estimation error).
ConditionParams<double> with_error_scaled(ConditionParams<double> c, double s) {
  c.gamma *= s;
  c.M *= s;
  c.Mdot *= s;
  c.m1 *= s;
  c.m2 *= s * s;
  return c;
}

/// The sum of the magnitudes of every term the families add up: a few ulps of it bound the rounding error
/// of a double evaluation of any family's b.
double magnitude_of_terms(const Vec2& p_hat, const ConditionParams<double>& c) {
  const double wa = c.w * c.alpha;
  return 1.0 + wa * (p_hat.squaredNorm() + 4.0 * c.R * c.R + 4.0 * c.R * c.gamma + c.gamma * c.gamma) + c.gamma * c.kb +
         2.0 * c.gamma_h * c.M * (c.alpha * c.M + std::abs(c.Mdot)) +
         2.0 / c.eta * (c.kb * c.m1 + wa * (c.m2 + 4.0 * c.R * c.m1));
}

template <class T>
class FamilyConformance : public ::testing::Test {};
using Scalars = ::testing::Types<double, Interval, Rational, Algebraic>;
TYPED_TEST_SUITE(FamilyConformance, Scalars);

TYPED_TEST(FamilyConformance, NormalIsTheEstimateAndValueIsFaithfulToDouble) {
  using T = TypeParam;
  EXPECT_TRUE(rc::check(std::string("a = p_hat, b within rounding of double, in ") + Reading<T>::name, [] {
    const Vec2 p_hat = *gen::position_in_annulus(0.01, 8.0);
    const ConditionParams<double> c = *gen::condition_params();
    for (Family f : kFamilies) {
      if (!evaluates<T>(f)) continue;
      const HalfPlane<T> h = halfplane_in<T>(f, p_hat, c);
      const HalfPlane<double> hd = family_halfplane<double>(f, p_hat, c);
      for (int i = 0; i < 2; ++i) {
        RC_ASSERT(Reading<T>::lo(h.a(i)) == p_hat(i));
        RC_ASSERT(Reading<T>::hi(h.a(i)) == p_hat(i));
      }
      if constexpr (std::is_same_v<T, Interval>) {
        RC_ASSERT(h.b.lo() <= hd.b);  // the interval encloses the double evaluation (both round the same formula)
        RC_ASSERT(hd.b <= h.b.hi());
      } else {
        RC_ASSERT(std::abs(Reading<T>::lo(h.b) - hd.b) <= 1e-13 * magnitude_of_terms(p_hat, c));
      }
    }
  }));
}

TYPED_TEST(FamilyConformance, EstimationAwareFamiliesAreNoMorePermissiveThanCorollary1) {
  using T = TypeParam;
  EXPECT_TRUE(rc::check(std::string("b_F <= b_cor1 with non-negative error terms, in ") + Reading<T>::name, [] {
    const Vec2 p_hat = *gen::position_in_annulus(0.01, 8.0);
    const ConditionParams<double> c = *constants_with_nonnegative_errors();
    const T b_cor1 = halfplane_in<T>(Family::cor1, p_hat, c).b;
    for (Family f : kFamilies) {
      if (f == Family::cor1 || !evaluates<T>(f)) continue;
      RC_ASSERT(no_more_permissive(halfplane_in<T>(f, p_hat, c).b, b_cor1));
    }
  }));
}

TYPED_TEST(FamilyConformance, MoreErrorIsNeverMorePermissive) {
  using T = TypeParam;
  EXPECT_TRUE(rc::check(std::string("b is non-increasing in the error terms, in ") + Reading<T>::name, [] {
    const Vec2 p_hat = *gen::position_in_annulus(0.01, 8.0);
    const ConditionParams<double> c = *constants_with_nonnegative_errors();
    const double s = *gen::real_in(1.0, 4.0);
    const ConditionParams<double> more = with_error_scaled(c, s);
    for (Family f : kFamilies) {
      if (!evaluates<T>(f)) continue;
      RC_ASSERT(no_more_permissive(halfplane_in<T>(f, p_hat, more).b, halfplane_in<T>(f, p_hat, c).b));
    }
  }));
}

TYPED_TEST(FamilyConformance, ZeroErrorIsCorollary1) {
  using T = TypeParam;
  EXPECT_TRUE(rc::check(std::string("no estimation error: every family is Corollary 1, in ") + Reading<T>::name, [] {
    const Vec2 p_hat = *gen::position_in_annulus(0.01, 8.0);
    const ConditionParams<double> c = with_error_scaled(*gen::condition_params(), 0.0);
    const T b_cor1 = halfplane_in<T>(Family::cor1, p_hat, c).b;
    for (Family f : kFamilies) {
      if (!evaluates<T>(f)) continue;
      const T b = halfplane_in<T>(f, p_hat, c).b;
      if constexpr (Reading<T>::exact) {
        RC_ASSERT(b == b_cor1);
      } else if constexpr (std::is_same_v<T, Interval>) {
        RC_ASSERT(!certainly_gt(b, b_cor1));  // the enclosures overlap
        RC_ASSERT(!certainly_gt(b_cor1, b));
      } else if (f != Family::prop1) {  // in double only (√‖p̂‖²)² differs from ‖p̂‖² by rounding
        RC_ASSERT(b == b_cor1);
      }
    }
  }));
}

TEST(FamilyConformanceOnBoxes, IntervalOnABoxEnclosesEveryPointOfIt) {
  EXPECT_TRUE(rc::check("F(X) contains F(x) for x in the box X", [] {
    const Vec2 centre = *gen::position_in_annulus(0.05, 8.0);
    const double half = *gen::real_in(1e-6, 0.05);
    const ConditionParams<double> c = *gen::condition_params();
    const Vec2 corner_lo = centre.array() - half, corner_hi = centre.array() + half;
    const Vec2 x = corner_lo.array() +
                   (corner_hi - corner_lo).array() * Vec2(*gen::real_in(0.0, 1.0), *gen::real_in(0.0, 1.0)).array();
    for (Family f : kFamilies) {
      const HalfPlane<double> at_point = family_halfplane<double>(f, x, c);
      HalfPlane<Interval> on_box{};
      {
        const RoundingGuard guard;
        on_box = family_halfplane<Interval>(
            f, Vec2T<Interval>(Interval(corner_lo(0), corner_hi(0)), Interval(corner_lo(1), corner_hi(1))),
            c.cast<Interval>());
      }
      RC_ASSERT(on_box.b.lo() <= at_point.b);
      RC_ASSERT(at_point.b <= on_box.b.hi());
    }
  }));
}

}  // namespace
}  // namespace relsafe
