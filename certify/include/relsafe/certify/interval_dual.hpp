#pragma once
// Forward-mode derivatives over intervals, for the prover's mean-value (centred) form.
//
// `IntervalDual` carries an enclosure of a value and of its gradient with respect to the box's
// coordinates. Evaluating a claim's templated formula in it gives, on a box X, enclosures of f(X) and
// of ∇f(X); then for the box's midpoint m
//     f(X) ⊆ f(m) + Σ_j ∇_j f(X) · (X_j − m_j)            (mean-value theorem)
// which converges quadratically in the box width where the natural interval extension converges
// linearly. `max` of two functions is Lipschitz: its gradient set is the hull of both gradients where
// the branch is undecided (Lebourg's mean-value theorem for Clarke's generalized gradient); `sqrt` at a
// box touching 0 has an unbounded gradient, marked non-finite so the centred form is skipped.
// All arithmetic runs under the caller's RoundingGuard, like Interval itself.
#include <algorithm>
#include <array>
#include <limits>

#include "relsafe/certify/interval.hpp"

namespace relsafe::certify::detail {

inline constexpr int kDualDim = 6;

struct IntervalDual {
  Interval v;
  std::array<Interval, kDualDim> d{};
  /// Only d[0 .. n) may be non-zero (the others are exactly 0): a box of 3 coordinates (the duality
  /// prover's boundary claims) or 4 pays for 3 or 4 components, not kDualDim. Each component is computed
  /// from the same components of the operands only, so the ones below n do not depend on n.
  int n = 0;

  IntervalDual() = default;
  IntervalDual(double x) : v(x) {}           // NOLINT: constants, as for Interval
  IntervalDual(const Interval& x) : v(x) {}  // NOLINT
  static IntervalDual variable(const Interval& x, int i) {
    IntervalDual r(x);
    r.d[static_cast<std::size_t>(i)] = Interval(1.0);
    r.n = i + 1;
    return r;
  }
  /// The number of components an operation on a and b computes.
  static std::size_t active(const IntervalDual& a, const IntervalDual& b) {
    return static_cast<std::size_t>(std::max(a.n, b.n));
  }

  IntervalDual operator-() const {
    IntervalDual r;
    r.v = -v;
    r.n = n;
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) r.d[j] = -d[j];
    return r;
  }
  friend IntervalDual operator+(const IntervalDual& a, const IntervalDual& b) {
    IntervalDual r;
    r.v = a.v + b.v;
    r.n = std::max(a.n, b.n);
    for (std::size_t j = 0, m = active(a, b); j < m; ++j) r.d[j] = a.d[j] + b.d[j];
    return r;
  }
  friend IntervalDual operator-(const IntervalDual& a, const IntervalDual& b) {
    IntervalDual r;
    r.v = a.v - b.v;
    r.n = std::max(a.n, b.n);
    for (std::size_t j = 0, m = active(a, b); j < m; ++j) r.d[j] = a.d[j] - b.d[j];
    return r;
  }
  friend IntervalDual operator*(const IntervalDual& a, const IntervalDual& b) {
    IntervalDual r;
    r.n = std::max(a.n, b.n);
    if (&a == &b) {  // a square: value ≥ 0, gradient 2a·∇a
      r.v = a.v * a.v;
      const Interval two_a = Interval(2.0) * a.v;
      for (std::size_t j = 0; j < static_cast<std::size_t>(a.n); ++j) r.d[j] = two_a * a.d[j];
      return r;
    }
    r.v = a.v * b.v;
    for (std::size_t j = 0, m = active(a, b); j < m; ++j) r.d[j] = a.v * b.d[j] + b.v * a.d[j];
    return r;
  }
  friend IntervalDual operator/(const IntervalDual& a, const IntervalDual& b) {
    IntervalDual r;
    r.v = a.v / b.v;
    r.n = std::max(a.n, b.n);
    for (std::size_t j = 0, m = active(a, b); j < m; ++j) r.d[j] = (a.d[j] - r.v * b.d[j]) / b.v;
    return r;
  }
  IntervalDual& operator+=(const IntervalDual& o) { return *this = *this + o; }
  IntervalDual& operator-=(const IntervalDual& o) { return *this = *this - o; }
  IntervalDual& operator*=(const IntervalDual& o) { return *this = *this * o; }
  IntervalDual& operator/=(const IntervalDual& o) { return *this = *this / o; }

  friend bool operator>(const IntervalDual& a, const IntervalDual& b) { return a.v > b.v; }
  friend bool operator<(const IntervalDual& a, const IntervalDual& b) { return a.v < b.v; }
  friend bool operator>=(const IntervalDual& a, const IntervalDual& b) { return a.v >= b.v; }
  friend bool operator<=(const IntervalDual& a, const IntervalDual& b) { return a.v <= b.v; }
};

inline Interval hull(const Interval& a, const Interval& b) {
  return Interval(std::min(a.lo(), b.lo()), std::max(a.hi(), b.hi()));
}

inline IntervalDual dual_sqrt(const IntervalDual& x) {
  IntervalDual r;
  r.v = interval_sqrt(x.v);
  if (!(r.v.lo() > 0.0)) {  // every component unbounded, as the file comment says
    const double inf = std::numeric_limits<double>::infinity();
    for (auto& g : r.d) g = Interval(-inf, inf);
    r.n = kDualDim;
    return r;
  }
  r.n = x.n;
  const Interval two_root = Interval(2.0) * r.v;
  for (std::size_t j = 0; j < static_cast<std::size_t>(x.n); ++j) r.d[j] = x.d[j] / two_root;
  return r;
}

inline IntervalDual dual_max(const IntervalDual& a, const IntervalDual& b) {
  if (a.v.lo() >= b.v.hi()) return a;
  if (b.v.lo() >= a.v.hi()) return b;
  IntervalDual r;
  r.v = interval_max(a.v, b.v);
  r.n = std::max(a.n, b.n);
  for (std::size_t j = 0, m = IntervalDual::active(a, b); j < m; ++j) r.d[j] = hull(a.d[j], b.d[j]);
  return r;
}

}  // namespace relsafe::certify::detail

namespace relsafe {
template <>
struct ScalarOps<certify::detail::IntervalDual> {
  static certify::detail::IntervalDual sqrt(const certify::detail::IntervalDual& x) {
    return certify::detail::dual_sqrt(x);
  }
  static certify::detail::IntervalDual max(const certify::detail::IntervalDual& a,
                                           const certify::detail::IntervalDual& b) {
    return certify::detail::dual_max(a, b);
  }
};
}  // namespace relsafe

namespace Eigen {
template <>
struct NumTraits<relsafe::certify::detail::IntervalDual>
    : relsafe::DoubleBasedNumTraits<relsafe::certify::detail::IntervalDual, 14, 40> {};
}  // namespace Eigen
