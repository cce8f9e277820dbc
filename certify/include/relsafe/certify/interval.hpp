#pragma once
/// @file interval.hpp
/// A sound interval scalar for the templated safety formulas: CGAL's Interval_nt<false> (outward
/// rounding by running the FPU upward), wrapped so that the core's and verify's formulas — written
/// once, templated on the scalar — evaluate to an enclosure of every value they take on a box.
///
/// Rounding-mode protocol (CGAL's): every arithmetic operation on `Interval` must run while a
/// `RoundingGuard` is alive on the calling thread; the guard switches the FPU to rounding upward and
/// restores it on destruction. Constructing an `Interval` from doubles needs no guard. Do not call
/// code that relies on round-to-nearest (printing, the double-precision falsifier) under a guard.
///
/// Comparisons. The formulas branch in two places only (the circle chart of the boundary claims and
/// `max`), both continuous across the branch. `a > b` on intervals returns the answer that holds for
/// every pair of values when there is one, and also when the intervals touch at a single value (a ≥ b
/// everywhere, with equality possible): at that value the two branches agree, so either branch
/// encloses the function. Otherwise the comparison is undecided and throws `UndecidedBranch`; the
/// prover then splits the box. `max` is the interval hull of the maxima and never branches.
#include <CGAL/Interval_nt.h>

#include <Eigen/Core>
#include <limits>
#include <stdexcept>

#include "relsafe/core/scalar.hpp"

namespace relsafe::certify {

/// Thrown by a comparison whose outcome differs across the interval (see the file comment).
struct UndecidedBranch : std::runtime_error {
  UndecidedBranch() : std::runtime_error("interval comparison undecided on this box") {}
};

using RoundingGuard = CGAL::Protect_FPU_rounding<true>;

class Interval {
 public:
  using Base = CGAL::Interval_nt<false>;

  Interval() : b_(0.0) {}
  Interval(double x) : b_(x) {}  // NOLINT: implicit, so that T(2), T(0) work in the formulas
  Interval(double lo, double hi) : b_(lo, hi) {}
  explicit Interval(const Base& b) : b_(b) {}

  double lo() const { return b_.inf(); }
  double hi() const { return b_.sup(); }
  double width() const { return b_.sup() - b_.inf(); }
  bool is_finite() const { return std::isfinite(b_.inf()) && std::isfinite(b_.sup()); }
  const Base& base() const { return b_; }

  Interval operator-() const { return Interval(-b_); }
  Interval& operator+=(const Interval& o) {
    b_ += o.b_;
    return *this;
  }
  Interval& operator-=(const Interval& o) {
    b_ -= o.b_;
    return *this;
  }
  Interval& operator*=(const Interval& o) {
    b_ *= o.b_;
    return *this;
  }
  Interval& operator/=(const Interval& o) {
    b_ /= o.b_;
    return *this;
  }
  friend Interval operator+(const Interval& a, const Interval& b) { return Interval(a.b_ + b.b_); }
  friend Interval operator-(const Interval& a, const Interval& b) { return Interval(a.b_ - b.b_); }
  friend Interval operator*(const Interval& a, const Interval& b) {
    // The same object times itself is a square (≥ 0, tighter than the product of two independent
    // copies): the formulas write ‖a‖² as a(0)·a(0) + a(1)·a(1).
    if (&a == &b) return Interval(CGAL::square(a.b_));
    return Interval(a.b_ * b.b_);
  }
  friend Interval operator/(const Interval& a, const Interval& b) { return Interval(a.b_ / b.b_); }

  /// a > b decided on the whole box (touching intervals count as decided; see the file comment).
  friend bool operator>(const Interval& a, const Interval& b) {
    if (a.lo() > b.hi()) return true;
    if (a.hi() <= b.lo()) return false;
    if (a.lo() >= b.hi()) return true;
    throw UndecidedBranch();
  }
  friend bool operator<(const Interval& a, const Interval& b) { return b > a; }
  friend bool operator>=(const Interval& a, const Interval& b) { return !(b > a); }
  friend bool operator<=(const Interval& a, const Interval& b) { return !(a > b); }

  /// Certain relations, for the prover's decisions (never throw).
  friend bool certainly_le(const Interval& a, const Interval& b) { return a.hi() <= b.lo(); }
  friend bool certainly_gt(const Interval& a, const Interval& b) { return a.lo() > b.hi(); }

 private:
  Base b_;
};

inline Interval interval_sqrt(const Interval& x) {
  // CGAL clamps a negative lower bound to 0: sound for the squared norms the formulas take roots of.
  return Interval(CGAL::sqrt(x.base()));
}
inline Interval interval_max(const Interval& a, const Interval& b) {
  return Interval(std::max(a.lo(), b.lo()), std::max(a.hi(), b.hi()));
}

}  // namespace relsafe::certify

namespace relsafe {
template <>
struct ScalarOps<certify::Interval> {
  static certify::Interval sqrt(const certify::Interval& x) { return certify::interval_sqrt(x); }
  static certify::Interval max(const certify::Interval& a, const certify::Interval& b) {
    return certify::interval_max(a, b);
  }
};
}  // namespace relsafe

namespace Eigen {
template <>
struct NumTraits<relsafe::certify::Interval> : relsafe::DoubleBasedNumTraits<relsafe::certify::Interval, 2, 4> {};
}  // namespace Eigen
