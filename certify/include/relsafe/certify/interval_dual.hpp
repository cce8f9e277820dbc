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
#include <bit>
#include <limits>

#include "relsafe/certify/interval.hpp"

namespace relsafe::certify::detail {

inline constexpr int kDualDim = 6;

struct IntervalDual {
  Interval v;
  std::array<Interval, kDualDim> d{};
  /// The components that may be non-zero (bit j: d[j]); the others are exactly 0 and never computed. Coordinate i
  /// makes component i live, so an operation pays for the coordinates its operands depend on: e_x·e_x for one
  /// component, a constant times f for f's (one product each, the constant's derivative being 0). A component is
  /// computed from the same components of the operands only, and a term with a zero factor is left out (x + 0 = x
  /// exactly), so the enclosures are those of the full 6-component form.
  unsigned live = 0;

  IntervalDual() = default;
  IntervalDual(double x) : v(x) {}           // NOLINT: constants, as for Interval
  IntervalDual(const Interval& x) : v(x) {}  // NOLINT
  static IntervalDual variable(const Interval& x, int i) {
    IntervalDual r(x);
    r.d[static_cast<std::size_t>(i)] = Interval(1.0);
    r.live = 1u << i;
    return r;
  }
  bool has(std::size_t j) const { return (live >> j) & 1u; }
  /// Calls f(j) for every j in the mask, in increasing order.
  template <class F>
  static void for_each(unsigned mask, F&& f) {
    for (; mask != 0; mask &= mask - 1) f(static_cast<std::size_t>(std::countr_zero(mask)));
  }

  IntervalDual operator-() const {
    IntervalDual r;
    r.v = -v;
    r.live = live;
    for_each(live, [&](std::size_t j) { r.d[j] = -d[j]; });
    return r;
  }
  friend IntervalDual operator+(const IntervalDual& a, const IntervalDual& b) {
    IntervalDual r;
    r.v = a.v + b.v;
    r.live = a.live | b.live;
    for_each(r.live, [&](std::size_t j) { r.d[j] = !b.has(j) ? a.d[j] : !a.has(j) ? b.d[j] : a.d[j] + b.d[j]; });
    return r;
  }
  friend IntervalDual operator-(const IntervalDual& a, const IntervalDual& b) {
    IntervalDual r;
    r.v = a.v - b.v;
    r.live = a.live | b.live;
    for_each(r.live, [&](std::size_t j) { r.d[j] = !b.has(j) ? a.d[j] : !a.has(j) ? -b.d[j] : a.d[j] - b.d[j]; });
    return r;
  }
  friend IntervalDual operator*(const IntervalDual& a, const IntervalDual& b) {
    IntervalDual r;
    r.live = a.live | b.live;
    if (&a == &b) {  // a square: value ≥ 0, gradient 2a·∇a
      r.v = a.v * a.v;
      if (a.live == 0) return r;
      const Interval two_a = Interval(2.0) * a.v;
      for_each(a.live, [&](std::size_t j) { r.d[j] = two_a * a.d[j]; });
      return r;
    }
    r.v = a.v * b.v;
    for_each(r.live, [&](std::size_t j) {
      r.d[j] = !b.has(j) ? b.v * a.d[j] : !a.has(j) ? a.v * b.d[j] : a.v * b.d[j] + b.v * a.d[j];
    });
    return r;
  }
  friend IntervalDual operator/(const IntervalDual& a, const IntervalDual& b) {
    IntervalDual r;
    r.v = a.v / b.v;
    r.live = a.live | b.live;
    for_each(r.live, [&](std::size_t j) {
      r.d[j] = !b.has(j) ? a.d[j] / b.v : !a.has(j) ? -(r.v * b.d[j]) / b.v : (a.d[j] - r.v * b.d[j]) / b.v;
    });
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
    r.live = (1u << kDualDim) - 1;
    return r;
  }
  r.live = x.live;
  const Interval two_root = Interval(2.0) * r.v;
  IntervalDual::for_each(x.live, [&](std::size_t j) { r.d[j] = x.d[j] / two_root; });
  return r;
}

inline IntervalDual dual_max(const IntervalDual& a, const IntervalDual& b) {
  if (a.v.lo() >= b.v.hi()) return a;
  if (b.v.lo() >= a.v.hi()) return b;
  IntervalDual r;
  r.v = interval_max(a.v, b.v);
  r.live = a.live | b.live;
  IntervalDual::for_each(r.live, [&](std::size_t j) { r.d[j] = hull(a.d[j], b.d[j]); });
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
