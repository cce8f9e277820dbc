#pragma once
/// @file rational_interval.hpp
/// The proof checker's scalar: a closed interval [lo, hi] with GMP rational endpoints (mpq_class). Every
/// operation computes the exact endpoints of the result and rounds them outward to dyadic rationals of
/// kPrecisionBits significant bits (round_dyadic), which keeps the numbers small: no floating point, no
/// rounding modes. Invariant (checked by the unit tests): for every x in X and y in Y, x ∘ y ∈ X ∘ Y.
///
/// As the prover's Interval (certify/interval.hpp) it evaluates the claims' templated formulas: the same
/// object times itself is a square (≥ 0); `a > b` is decided when it holds for every pair of values or the
/// intervals touch at one value, and otherwise throws UndecidedComparison; max is the hull of the maxima;
/// sqrt clamps a negative lower end to 0 (the formulas take roots of squared norms) and bounds the root by
/// integer square roots, verified by squaring. Division by an interval containing 0 throws.
#include <gmpxx.h>

#include <Eigen/Core>
#include <stdexcept>

#include "relsafe/core/scalar.hpp"

namespace relsafe::proofcheck {

inline constexpr int kPrecisionBits = 96;

struct UndecidedComparison : std::runtime_error {
  UndecidedComparison() : std::runtime_error("a comparison of the formula is undecided on the box") {}
};

/// m · 2^e, exactly.
mpq_class times_power_of_two(const mpz_class& m, long e);
/// q rounded down (up = false) or up to a dyadic rational m·2^k with |m| < 2^bits (exact when q is one).
mpq_class round_dyadic(const mpq_class& q, int bits, bool up);
/// Rational bounds lo ≤ √q ≤ hi (q ≥ 0), checked by squaring, with about `bits` significant bits.
mpq_class sqrt_lower(const mpq_class& q, int bits);
mpq_class sqrt_upper(const mpq_class& q, int bits);

class RationalInterval {
 public:
  RationalInterval() : lo_(0), hi_(0) {}
  RationalInterval(double x) : lo_(x), hi_(x) {}  // NOLINT: exact; implicit, so that T(2), T(0) work in the formulas
  RationalInterval(const mpq_class& x) : lo_(x), hi_(x) {}  // NOLINT
  RationalInterval(const mpq_class& lo, const mpq_class& hi);  ///< throws std::invalid_argument unless lo ≤ hi

  const mpq_class& lo() const { return lo_; }
  const mpq_class& hi() const { return hi_; }

  RationalInterval operator-() const;
  friend RationalInterval operator+(const RationalInterval& a, const RationalInterval& b);
  friend RationalInterval operator-(const RationalInterval& a, const RationalInterval& b);
  friend RationalInterval operator*(const RationalInterval& a, const RationalInterval& b);
  friend RationalInterval operator/(const RationalInterval& a, const RationalInterval& b);
  RationalInterval& operator+=(const RationalInterval& o) { return *this = *this + o; }
  RationalInterval& operator-=(const RationalInterval& o) { return *this = *this - o; }
  RationalInterval& operator*=(const RationalInterval& o) { return *this = *this * o; }
  RationalInterval& operator/=(const RationalInterval& o) { return *this = *this / o; }

  friend bool operator>(const RationalInterval& a, const RationalInterval& b) {
    if (a.lo_ > b.hi_) return true;
    if (a.hi_ <= b.lo_) return false;
    if (a.lo_ >= b.hi_) return true;
    throw UndecidedComparison();
  }
  friend bool operator<(const RationalInterval& a, const RationalInterval& b) { return b > a; }
  friend bool operator>=(const RationalInterval& a, const RationalInterval& b) { return !(b > a); }
  friend bool operator<=(const RationalInterval& a, const RationalInterval& b) { return !(a > b); }

 private:
  mpq_class lo_, hi_;
};

RationalInterval rational_sqrt(const RationalInterval& x);
RationalInterval rational_max(const RationalInterval& a, const RationalInterval& b);
/// a ∩ b, or a when they do not meet.
RationalInterval intersect(const RationalInterval& a, const RationalInterval& b);

/// Forward-mode derivatives over RationalInterval, for the mean-value form f(X) ⊆ f(m) + Σ ∇_j f(X)(X_j − m_j):
/// the value and an enclosure of the gradient on the box (`unbounded` where √ meets 0). max takes the hull
/// of both gradients where undecided (Clarke's generalized gradient).
struct RationalDual {
  static constexpr int kDim = 6;
  RationalInterval v;
  std::array<RationalInterval, kDim> d{};
  int n = 0;  ///< d[n..] are 0: constants carry no gradient, and a box of n coordinates needs only n
  bool unbounded = false;

  RationalDual() = default;
  RationalDual(double x) : v(x) {}  // NOLINT
  RationalDual(const RationalInterval& x) : v(x) {}  // NOLINT
  static RationalDual variable(const RationalInterval& x, int i, int dimension) {
    RationalDual r(x);
    r.n = dimension;
    r.d[static_cast<std::size_t>(i)] = RationalInterval(1.0);
    return r;
  }
  RationalDual operator-() const;
  friend RationalDual operator+(const RationalDual& a, const RationalDual& b);
  friend RationalDual operator-(const RationalDual& a, const RationalDual& b);
  friend RationalDual operator*(const RationalDual& a, const RationalDual& b);
  friend RationalDual operator/(const RationalDual& a, const RationalDual& b);
  RationalDual& operator+=(const RationalDual& o) { return *this = *this + o; }
  RationalDual& operator-=(const RationalDual& o) { return *this = *this - o; }
  RationalDual& operator*=(const RationalDual& o) { return *this = *this * o; }
  RationalDual& operator/=(const RationalDual& o) { return *this = *this / o; }
  friend bool operator>(const RationalDual& a, const RationalDual& b) { return a.v > b.v; }
  friend bool operator<(const RationalDual& a, const RationalDual& b) { return a.v < b.v; }
  friend bool operator>=(const RationalDual& a, const RationalDual& b) { return a.v >= b.v; }
  friend bool operator<=(const RationalDual& a, const RationalDual& b) { return a.v <= b.v; }
};

RationalDual dual_sqrt(const RationalDual& x);
RationalDual dual_max(const RationalDual& a, const RationalDual& b);

}  // namespace relsafe::proofcheck

namespace relsafe {
template <>
struct ScalarOps<proofcheck::RationalInterval> {
  static proofcheck::RationalInterval sqrt(const proofcheck::RationalInterval& x) { return proofcheck::rational_sqrt(x); }
  static proofcheck::RationalInterval max(const proofcheck::RationalInterval& a, const proofcheck::RationalInterval& b) {
    return proofcheck::rational_max(a, b);
  }
};
template <>
struct ScalarOps<proofcheck::RationalDual> {
  static proofcheck::RationalDual sqrt(const proofcheck::RationalDual& x) { return proofcheck::dual_sqrt(x); }
  static proofcheck::RationalDual max(const proofcheck::RationalDual& a, const proofcheck::RationalDual& b) {
    return proofcheck::dual_max(a, b);
  }
};
}  // namespace relsafe

namespace Eigen {
template <>
struct NumTraits<relsafe::proofcheck::RationalInterval>
    : relsafe::DoubleBasedNumTraits<relsafe::proofcheck::RationalInterval, 8, 16> {};
template <>
struct NumTraits<relsafe::proofcheck::RationalDual> : relsafe::DoubleBasedNumTraits<relsafe::proofcheck::RationalDual, 56, 160> {};
}  // namespace Eigen
