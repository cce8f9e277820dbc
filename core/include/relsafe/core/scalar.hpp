#pragma once
/// @file scalar.hpp
/// Customization point for the scalar type the safety formulas are evaluated in.
///
/// Every condition family is written once, templated on the scalar `T`, and evaluated in `double`
/// (filter, simulator, falsifier), in a sound interval type (prover) and in exact numbers (witness
/// re-check). The few non-field operations the formulas need go through `ScalarOps<T>`, so a number
/// type whose `max` or `sqrt` is spelled differently only specializes this struct.
#include <algorithm>
#include <cmath>
#include <limits>

namespace relsafe {

template <class T>
struct ScalarOps {
  static T sqrt(const T& x) {
    using std::sqrt;
    return sqrt(x);
  }
  static T max(const T& a, const T& b) {
    using std::max;
    return max(a, b);
  }
};

template <class T>
T scalar_sqrt(const T& x) {
  return ScalarOps<T>::sqrt(x);
}
template <class T>
T scalar_max(const T& a, const T& b) {
  return ScalarOps<T>::max(a, b);
}

/// Eigen::NumTraits of a number type built on double (dual numbers, intervals): a specialization
/// `template <> struct Eigen::NumTraits<X> : DoubleBasedNumTraits<X, add, mul> {};` states only the
/// costs of + and × in double operations; precision and flags are double's.
template <class T, int AddCostOps, int MulCostOps>
struct DoubleBasedNumTraits {
  using Real = T;
  using NonInteger = T;
  using Nested = T;
  using Literal = T;
  static inline T epsilon() { return T(std::numeric_limits<double>::epsilon()); }
  static inline T dummy_precision() { return T(1e-12); }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
  enum {
    IsInteger = 0,
    IsSigned = 1,
    IsComplex = 0,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = AddCostOps,
    MulCost = MulCostOps
  };
};

}  // namespace relsafe
