#pragma once
// Internal: forward-mode automatic differentiation for the claim functions.
//
// `Dual<N>` carries a value and its gradient with respect to N inputs; `Dual2<N>` adds the Hessian.
// The claim functions are templated on the scalar type, so the falsifier gets exact first derivatives
// (SLSQP, L-BFGS) and exact second derivatives (Ipopt's Hessian of the Lagrangian) of the very same
// formulas it evaluates in double: no finite differences and no second copy of a formula.
//
// Identities (checked by tests/verify/claims_test.cpp against central differences):
//   d(f·g) = f dg + g df,   d(f/g) = (g df − f dg)/g²,   d√f = df / (2√f)   (taken as 0 at f = 0),
//   H(f·g) = f H_g + g H_f + df dgᵀ + dg dfᵀ,   H(√f) = H_f/(2√f) − df dfᵀ/(4 f^{3/2}).
#include <Eigen/Core>
#include <cmath>

#include "relsafe/core/scalar.hpp"

namespace relsafe::verify::detail {

template <int N>
struct Dual {
  using Grad = Eigen::Matrix<double, N, 1>;
  double v = 0.0;
  Grad d = Grad::Zero();

  Dual() = default;
  explicit Dual(double x) : v(x) {}
  Dual(double x, const Grad& g) : v(x), d(g) {}
  /// The i-th input variable with value x.
  static Dual variable(double x, int i) {
    Dual r(x);
    r.d(i) = 1.0;
    return r;
  }

  Dual operator-() const { return {-v, -d}; }
  Dual& operator+=(const Dual& o) { v += o.v; d += o.d; return *this; }
  Dual& operator-=(const Dual& o) { v -= o.v; d -= o.d; return *this; }
  Dual& operator*=(const Dual& o) { *this = *this * o; return *this; }
  Dual& operator/=(const Dual& o) { *this = *this / o; return *this; }
  friend Dual operator+(const Dual& a, const Dual& b) { return {a.v + b.v, a.d + b.d}; }
  friend Dual operator-(const Dual& a, const Dual& b) { return {a.v - b.v, a.d - b.d}; }
  friend Dual operator*(const Dual& a, const Dual& b) { return {a.v * b.v, a.v * b.d + b.v * a.d}; }
  friend Dual operator/(const Dual& a, const Dual& b) {
    const double q = a.v / b.v;
    return {q, (a.d - q * b.d) / b.v};
  }
  friend bool operator<(const Dual& a, const Dual& b) { return a.v < b.v; }
  friend bool operator>(const Dual& a, const Dual& b) { return a.v > b.v; }
  friend bool operator<=(const Dual& a, const Dual& b) { return a.v <= b.v; }
  friend bool operator>=(const Dual& a, const Dual& b) { return a.v >= b.v; }
  friend bool operator==(const Dual& a, const Dual& b) { return a.v == b.v; }
  friend bool operator!=(const Dual& a, const Dual& b) { return a.v != b.v; }
};

template <int N>
Dual<N> sqrt(const Dual<N>& a) {
  const double s = std::sqrt(a.v);
  // √ is not differentiable at 0; its one-sided derivative is +∞. Use 0 (a subgradient of the
  // smoothed problem) so the optimizers never see a NaN.
  return {s, s > 0.0 ? Eigen::Matrix<double, N, 1>(a.d / (2.0 * s)) : Eigen::Matrix<double, N, 1>::Zero()};
}

template <int N>
struct Dual2 {
  using Grad = Eigen::Matrix<double, N, 1>;
  using Hess = Eigen::Matrix<double, N, N>;
  double v = 0.0;
  Grad d = Grad::Zero();
  Hess H = Hess::Zero();

  Dual2() = default;
  explicit Dual2(double x) : v(x) {}
  Dual2(double x, const Grad& g, const Hess& h) : v(x), d(g), H(h) {}
  static Dual2 variable(double x, int i) {
    Dual2 r(x);
    r.d(i) = 1.0;
    return r;
  }

  Dual2 operator-() const { return {-v, -d, -H}; }
  Dual2& operator+=(const Dual2& o) { v += o.v; d += o.d; H += o.H; return *this; }
  Dual2& operator-=(const Dual2& o) { v -= o.v; d -= o.d; H -= o.H; return *this; }
  Dual2& operator*=(const Dual2& o) { *this = *this * o; return *this; }
  Dual2& operator/=(const Dual2& o) { *this = *this / o; return *this; }
  friend Dual2 operator+(const Dual2& a, const Dual2& b) { return {a.v + b.v, a.d + b.d, a.H + b.H}; }
  friend Dual2 operator-(const Dual2& a, const Dual2& b) { return {a.v - b.v, a.d - b.d, a.H - b.H}; }
  friend Dual2 operator*(const Dual2& a, const Dual2& b) {
    const Hess cross = a.d * b.d.transpose();
    return {a.v * b.v, a.v * b.d + b.v * a.d, a.v * b.H + b.v * a.H + cross + cross.transpose()};
  }
  friend Dual2 operator/(const Dual2& a, const Dual2& b) { return a * reciprocal(b); }
  /// 1/b: d = −db/b², H = −H_b/b² + 2 db dbᵀ/b³.
  friend Dual2 reciprocal(const Dual2& b) {
    const double r = 1.0 / b.v;
    return {r, -r * r * b.d, -r * r * b.H + 2.0 * r * r * r * (b.d * b.d.transpose())};
  }
  friend bool operator<(const Dual2& a, const Dual2& b) { return a.v < b.v; }
  friend bool operator>(const Dual2& a, const Dual2& b) { return a.v > b.v; }
  friend bool operator<=(const Dual2& a, const Dual2& b) { return a.v <= b.v; }
  friend bool operator>=(const Dual2& a, const Dual2& b) { return a.v >= b.v; }
  friend bool operator==(const Dual2& a, const Dual2& b) { return a.v == b.v; }
  friend bool operator!=(const Dual2& a, const Dual2& b) { return a.v != b.v; }
};

template <int N>
Dual2<N> sqrt(const Dual2<N>& a) {
  const double s = std::sqrt(a.v);
  if (!(s > 0.0)) return Dual2<N>(s);  // see Dual's sqrt
  return {s, a.d / (2.0 * s), a.H / (2.0 * s) - (a.d * a.d.transpose()) / (4.0 * s * s * s)};
}

}  // namespace relsafe::verify::detail

namespace relsafe {
template <int N>
struct ScalarOps<verify::detail::Dual<N>> {
  using D = verify::detail::Dual<N>;
  static D sqrt(const D& x) { return verify::detail::sqrt(x); }
  static D max(const D& a, const D& b) { return a.v >= b.v ? a : b; }
};
template <int N>
struct ScalarOps<verify::detail::Dual2<N>> {
  using D = verify::detail::Dual2<N>;
  static D sqrt(const D& x) { return verify::detail::sqrt(x); }
  static D max(const D& a, const D& b) { return a.v >= b.v ? a : b; }
};
}  // namespace relsafe

namespace Eigen {
template <int N>
struct NumTraits<relsafe::verify::detail::Dual<N>> {
  using Real = relsafe::verify::detail::Dual<N>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = Real;
  static inline Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(1e-12); }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
  enum { IsInteger = 0, IsSigned = 1, IsComplex = 0, RequireInitialization = 1, ReadCost = 1, AddCost = N + 1, MulCost = 2 * N + 1 };
};
template <int N>
struct NumTraits<relsafe::verify::detail::Dual2<N>> {
  using Real = relsafe::verify::detail::Dual2<N>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = Real;
  static inline Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(1e-12); }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
  enum { IsInteger = 0, IsSigned = 1, IsComplex = 0, RequireInitialization = 1, ReadCost = 1, AddCost = N * N + N + 1, MulCost = 3 * N * N + 2 * N + 1 };
};
}  // namespace Eigen
