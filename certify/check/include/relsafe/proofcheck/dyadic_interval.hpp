#pragma once
/// @file dyadic_interval.hpp
/// The proof checker's scalar: a closed interval [lo, hi] whose endpoints are dyadic rationals m·2^e
/// (Dyadic: a GMP integer mantissa |m| ≤ 2^kPrecisionBits, stored in two inline limbs, and a `long`
/// exponent). Every operation computes its result's endpoints exactly in GMP integers (mpz, in reused
/// per-thread temporaries: no allocation per operation) and rounds them outward by truncating the mantissa
/// to kPrecisionBits bits — floor for a lower end, ceiling for an upper end. No floating point, no rounding
/// modes, no gcd. Invariant (checked by the unit and property tests against exact mpq results): for every
/// x in X and y in Y, x ∘ y ∈ X ∘ Y.
///
/// As the prover's Interval (certify/interval.hpp) it evaluates the claims' templated formulas: the same
/// object times itself is a square (≥ 0); `a > b` is decided when it holds for every pair of values or the
/// intervals touch at one value, and otherwise throws UndecidedComparison; max is the hull of the maxima;
/// sqrt clamps a negative lower end to 0 (the formulas take roots of squared norms) and bounds the root by
/// integer square roots whose remainder is checked. Division by an interval containing 0 throws.
#include <gmpxx.h>

#include <Eigen/Core>
#include <array>
#include <stdexcept>

#include "relsafe/core/scalar.hpp"

namespace relsafe::proofcheck {

/// Bits kept in an endpoint's mantissa (the prover's doubles have 53).
inline constexpr int kPrecisionBits = 96;

struct UndecidedComparison : std::runtime_error {
  UndecidedComparison() : std::runtime_error("a comparison of the formula is undecided on the box") {}
};

/// Which way a result that is not representable is rounded: down (towards −∞) or up (towards +∞).
enum class Round { down, up };

/// m·2^e as an exact rational.
mpq_class times_power_of_two(const mpz_class& m, long e);

/// m·2^e with |m| ≤ 2^kPrecisionBits, m in GMP's signed-magnitude limb form (trivially copyable).
class Dyadic {
 public:
  Dyadic() = default;         ///< 0
  explicit Dyadic(double x);  ///< exactly; throws std::invalid_argument unless finite
  /// q exactly when it is a dyadic rational of at most kPrecisionBits bits, else rounded `r`.
  static Dyadic of(const mpq_class& q, Round r);
  /// m·2^e rounded `r` to kPrecisionBits bits.
  static Dyadic of(const mpz_class& m, long e, Round r);

  int sign() const { return size_ > 0 ? 1 : (size_ < 0 ? -1 : 0); }
  long exponent() const { return exp_; }
  mpz_class mantissa() const;
  mpq_class to_mpq() const;  ///< exactly
  Dyadic operator-() const {
    Dyadic r = *this;
    r.size_ = -size_;
    return r;
  }
  /// The exact order (no rounding).
  friend int compare(const Dyadic& a, const Dyadic& b);
  friend bool operator<(const Dyadic& a, const Dyadic& b) { return compare(a, b) < 0; }
  friend bool operator>(const Dyadic& a, const Dyadic& b) { return compare(a, b) > 0; }
  friend bool operator<=(const Dyadic& a, const Dyadic& b) { return compare(a, b) <= 0; }
  friend bool operator>=(const Dyadic& a, const Dyadic& b) { return compare(a, b) >= 0; }
  friend bool operator==(const Dyadic& a, const Dyadic& b) { return compare(a, b) == 0; }

  /// a + b, a·b, a/b and √a (a ≥ 0), each the exact result rounded `r` (dyadic_interval.cpp argues each).
  friend Dyadic add(const Dyadic& a, const Dyadic& b, Round r);
  friend Dyadic mul(const Dyadic& a, const Dyadic& b, Round r);
  friend Dyadic div(const Dyadic& a, const Dyadic& b, Round r);  ///< b ≠ 0
  friend Dyadic sqrt(const Dyadic& a, Round r);                  ///< a ≥ 0

  /// For the implementation: a read-only mpz view of the mantissa (mpz_roinit_n over the inline limbs).
  mpz_srcptr view(__mpz_struct& storage) const;
  /// The mantissa m of z·2^e rounded `r` (z is consumed as scratch).
  static Dyadic rounded(mpz_ptr z, long e, Round r);

 private:
  std::array<mp_limb_t, 2> limbs_{};
  int size_ = 0;  ///< GMP convention: ±(number of limbs in use), 0 for 0
  long exp_ = 0;
};

class DyadicInterval {
 public:
  DyadicInterval() = default;
  DyadicInterval(double x) : lo_(x), hi_(x) {}  // NOLINT: exact; implicit, so that T(2), T(0) work in the formulas
  DyadicInterval(const Dyadic& x) : lo_(x), hi_(x) {}  // NOLINT
  /// The smallest interval of kPrecisionBits-bit endpoints around q (q itself when it is one).
  DyadicInterval(const mpq_class& q) : lo_(Dyadic::of(q, Round::down)), hi_(Dyadic::of(q, Round::up)) {}  // NOLINT
  DyadicInterval(const Dyadic& lo, const Dyadic& hi);       ///< throws std::invalid_argument unless lo ≤ hi
  DyadicInterval(const mpq_class& lo, const mpq_class& hi)  ///< [lo, hi] rounded outward
      : DyadicInterval(Dyadic::of(lo, Round::down), Dyadic::of(hi, Round::up)) {}

  const Dyadic& lo() const { return lo_; }
  const Dyadic& hi() const { return hi_; }

  DyadicInterval operator-() const { return DyadicInterval(-hi_, -lo_, 0); }
  friend DyadicInterval operator+(const DyadicInterval& a, const DyadicInterval& b);
  friend DyadicInterval operator-(const DyadicInterval& a, const DyadicInterval& b);
  friend DyadicInterval operator*(const DyadicInterval& a, const DyadicInterval& b);
  friend DyadicInterval operator/(const DyadicInterval& a, const DyadicInterval& b);
  DyadicInterval& operator+=(const DyadicInterval& o) { return *this = *this + o; }
  DyadicInterval& operator-=(const DyadicInterval& o) { return *this = *this - o; }
  DyadicInterval& operator*=(const DyadicInterval& o) { return *this = *this * o; }
  DyadicInterval& operator/=(const DyadicInterval& o) { return *this = *this / o; }

  friend bool operator>(const DyadicInterval& a, const DyadicInterval& b) {
    if (a.lo_ > b.hi_) return true;
    if (a.hi_ <= b.lo_) return false;
    if (a.lo_ >= b.hi_) return true;
    throw UndecidedComparison();
  }
  friend bool operator<(const DyadicInterval& a, const DyadicInterval& b) { return b > a; }
  friend bool operator>=(const DyadicInterval& a, const DyadicInterval& b) { return !(b > a); }
  friend bool operator<=(const DyadicInterval& a, const DyadicInterval& b) { return !(a > b); }

 private:
  DyadicInterval(const Dyadic& lo, const Dyadic& hi, int /*unchecked*/) : lo_(lo), hi_(hi) {}
  Dyadic lo_, hi_;
};

DyadicInterval dyadic_sqrt(const DyadicInterval& x);
DyadicInterval dyadic_max(const DyadicInterval& a, const DyadicInterval& b);
/// a ∩ b, or a when they do not meet.
DyadicInterval intersect(const DyadicInterval& a, const DyadicInterval& b);

/// Forward-mode derivatives over DyadicInterval, for the mean-value form f(X) ⊆ f(m) + Σ ∇_j f(X)(X_j − m_j):
/// the value (the natural enclosure: the same operations on the values) and an enclosure of the gradient on
/// the box (`unbounded` where √ meets 0). max takes the hull of both gradients where undecided (Clarke's
/// generalized gradient).
struct DyadicDual {
  static constexpr int kDim = 6;
  DyadicInterval v;
  std::array<DyadicInterval, kDim> d{};
  int n = 0;  ///< d[n..] are 0: constants carry no gradient, and a box of n coordinates needs only n
  bool unbounded = false;

  DyadicDual() = default;
  DyadicDual(double x) : v(x) {}                 // NOLINT
  DyadicDual(const DyadicInterval& x) : v(x) {}  // NOLINT
  static DyadicDual variable(const DyadicInterval& x, int i, int dimension) {
    DyadicDual r(x);
    r.n = dimension;
    r.d[static_cast<std::size_t>(i)] = DyadicInterval(1.0);
    return r;
  }
  DyadicDual operator-() const;
  friend DyadicDual operator+(const DyadicDual& a, const DyadicDual& b);
  friend DyadicDual operator-(const DyadicDual& a, const DyadicDual& b);
  friend DyadicDual operator*(const DyadicDual& a, const DyadicDual& b);
  friend DyadicDual operator/(const DyadicDual& a, const DyadicDual& b);
  DyadicDual& operator+=(const DyadicDual& o) { return *this = *this + o; }
  DyadicDual& operator-=(const DyadicDual& o) { return *this = *this - o; }
  DyadicDual& operator*=(const DyadicDual& o) { return *this = *this * o; }
  DyadicDual& operator/=(const DyadicDual& o) { return *this = *this / o; }
  friend bool operator>(const DyadicDual& a, const DyadicDual& b) { return a.v > b.v; }
  friend bool operator<(const DyadicDual& a, const DyadicDual& b) { return a.v < b.v; }
  friend bool operator>=(const DyadicDual& a, const DyadicDual& b) { return a.v >= b.v; }
  friend bool operator<=(const DyadicDual& a, const DyadicDual& b) { return a.v <= b.v; }
};

DyadicDual dual_sqrt(const DyadicDual& x);
DyadicDual dual_max(const DyadicDual& a, const DyadicDual& b);

}  // namespace relsafe::proofcheck

namespace relsafe {
template <>
struct ScalarOps<proofcheck::DyadicInterval> {
  static proofcheck::DyadicInterval sqrt(const proofcheck::DyadicInterval& x) { return proofcheck::dyadic_sqrt(x); }
  static proofcheck::DyadicInterval max(const proofcheck::DyadicInterval& a, const proofcheck::DyadicInterval& b) {
    return proofcheck::dyadic_max(a, b);
  }
};
template <>
struct ScalarOps<proofcheck::DyadicDual> {
  static proofcheck::DyadicDual sqrt(const proofcheck::DyadicDual& x) { return proofcheck::dual_sqrt(x); }
  static proofcheck::DyadicDual max(const proofcheck::DyadicDual& a, const proofcheck::DyadicDual& b) {
    return proofcheck::dual_max(a, b);
  }
};
}  // namespace relsafe

namespace Eigen {
template <>
struct NumTraits<relsafe::proofcheck::DyadicInterval>
    : relsafe::DoubleBasedNumTraits<relsafe::proofcheck::DyadicInterval, 8, 16> {};
template <>
struct NumTraits<relsafe::proofcheck::DyadicDual>
    : relsafe::DoubleBasedNumTraits<relsafe::proofcheck::DyadicDual, 56, 160> {};
}  // namespace Eigen
