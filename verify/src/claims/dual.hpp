#pragma once
// Internal: forward-mode automatic differentiation for the claim functions.
//
// `Dual<N>` carries a value and its gradient with respect to N inputs; `Dual2<N>` = `Dual<N, 2>` adds the
// Hessian. The claim functions are templated on the scalar type, so the falsifier gets exact first
// derivatives (SLSQP, L-BFGS) and exact second derivatives (Ipopt's Hessian of the Lagrangian) of the very
// same formulas it evaluates in double: no finite differences and no second copy of a formula.
//
// Identities (checked by tests/verify/claims_test.cpp against central differences):
//   d(f·g) = f dg + g df,   d(1/g) = −dg/g²,   d√f = df / (2√f)   (taken as 0 at f = 0),
//   H(f·g) = f H_g + g H_f + df dgᵀ + dg dfᵀ,   H(1/g) = −H_g/g² + 2 dg dgᵀ/g³,
//   H(√f) = H_f/(2√f) − df dfᵀ/(4 f^{3/2}).
#include <Eigen/Core>
#include <cmath>
#include <type_traits>

#include "relsafe/core/scalar.hpp"

namespace relsafe::verify::detail {

/// The Hessian slot of a first-order dual: holds nothing, so every Hessian term below is a no-op.
struct NoHessian {
  NoHessian operator-() const { return {}; }
  friend NoHessian operator+(NoHessian, NoHessian) { return {}; }
  friend NoHessian operator-(NoHessian, NoHessian) { return {}; }
};

/// A value with its gradient (Order 1) or its gradient and Hessian (Order 2) with respect to N inputs.
template <int N, int Order = 1>
struct Dual {
  static_assert(Order == 1 || Order == 2, "first or second derivatives");
  static constexpr bool kHessian = Order == 2;
  using Grad = Eigen::Matrix<double, N, 1>;
  using Hess = std::conditional_t<kHessian, Eigen::Matrix<double, N, N>, NoHessian>;

  double v = 0.0;
  Grad d = Grad::Zero();
  [[no_unique_address]] Hess H = zero_hessian();

  Dual() = default;
  explicit Dual(double x) : v(x) {}
  Dual(double x, const Grad& g, const Hess& h = zero_hessian()) : v(x), d(g), H(h) {}
  /// The i-th input variable with value x.
  static Dual variable(double x, int i) {
    Dual r(x);
    r.d(i) = 1.0;
    return r;
  }

  Dual operator-() const { return {-v, -d, -H}; }
  Dual& operator+=(const Dual& o) { return *this = *this + o; }
  Dual& operator-=(const Dual& o) { return *this = *this - o; }
  Dual& operator*=(const Dual& o) { return *this = *this * o; }
  Dual& operator/=(const Dual& o) { return *this = *this / o; }
  friend Dual operator+(const Dual& a, const Dual& b) { return {a.v + b.v, a.d + b.d, a.H + b.H}; }
  friend Dual operator-(const Dual& a, const Dual& b) { return {a.v - b.v, a.d - b.d, a.H - b.H}; }
  friend Dual operator*(const Dual& a, const Dual& b) {
    Dual r(a.v * b.v, a.v * b.d + b.v * a.d);
    if constexpr (kHessian) {
      const Hess cross = a.d * b.d.transpose();
      r.H = a.v * b.H + b.v * a.H + cross + cross.transpose();
    }
    return r;
  }
  friend Dual operator/(const Dual& a, const Dual& b) {
    if constexpr (kHessian) {
      return a * reciprocal(b);
    } else {
      const double q = a.v / b.v;
      return {q, (a.d - q * b.d) / b.v};
    }
  }
  /// 1/b.
  friend Dual reciprocal(const Dual& b) {
    const double r = 1.0 / b.v;
    Dual out(r, -r * r * b.d);
    if constexpr (kHessian) out.H = -r * r * b.H + 2.0 * r * r * r * (b.d * b.d.transpose());
    return out;
  }
  friend bool operator<(const Dual& a, const Dual& b) { return a.v < b.v; }
  friend bool operator>(const Dual& a, const Dual& b) { return a.v > b.v; }
  friend bool operator<=(const Dual& a, const Dual& b) { return a.v <= b.v; }
  friend bool operator>=(const Dual& a, const Dual& b) { return a.v >= b.v; }
  friend bool operator==(const Dual& a, const Dual& b) { return a.v == b.v; }
  friend bool operator!=(const Dual& a, const Dual& b) { return a.v != b.v; }

 private:
  static Hess zero_hessian() {
    if constexpr (kHessian) {
      return Hess::Zero();
    } else {
      return {};
    }
  }
};

template <int N>
using Dual2 = Dual<N, 2>;

/// √a. √ is not differentiable at 0 (its one-sided derivative is +∞): there the derivatives are taken
/// as 0 (a subgradient of the smoothed problem), so the optimizers never see a NaN.
template <int N, int Order>
Dual<N, Order> sqrt(const Dual<N, Order>& a) {
  const double s = std::sqrt(a.v);
  if (!(s > 0.0)) return Dual<N, Order>(s);
  Dual<N, Order> r(s, a.d / (2.0 * s));
  if constexpr (Order == 2) r.H = a.H / (2.0 * s) - (a.d * a.d.transpose()) / (4.0 * s * s * s);
  return r;
}

}  // namespace relsafe::verify::detail

namespace relsafe {
template <int N, int Order>
struct ScalarOps<verify::detail::Dual<N, Order>> {
  using D = verify::detail::Dual<N, Order>;
  static D sqrt(const D& x) { return verify::detail::sqrt(x); }
  static D max(const D& a, const D& b) { return a.v >= b.v ? a : b; }
};
}  // namespace relsafe

namespace Eigen {
template <int N, int Order>
struct NumTraits<relsafe::verify::detail::Dual<N, Order>>
    : relsafe::DoubleBasedNumTraits<relsafe::verify::detail::Dual<N, Order>, Order == 1 ? N + 1 : N * N + N + 1,
                                    Order == 1 ? 2 * N + 1 : 3 * N * N + 2 * N + 1> {};
}  // namespace Eigen
