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

}  // namespace relsafe
