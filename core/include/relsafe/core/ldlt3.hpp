#pragma once
/// @file ldlt3.hpp
/// x = A⁻¹ b for a symmetric 3 × 3 A (a covariance), by the operations of Eigen 3.4's `A.ldlt().solve(b)`
/// — the pivoted LDLᵀ of the lower triangle (largest remaining diagonal first), unit-lower forward
/// substitution, D⁻¹ (zero where |D_i| ≤ the smallest normal double), backward substitution — written out
/// for size 3, so the same bits (tests/core/ldlt3_test.cpp compares them) at a tenth of the instructions.
/// The NEES of every step of the simulator and the replay (e ᵀ P⁻¹ e) goes through it.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <utility>

namespace relsafe {

/// A.ldlt().solve(b) with the same bits. Matrices with a non-positive or non-finite pivot (singular,
/// indefinite, NaN) go to Eigen's own code.
inline Eigen::Vector3d ldlt_solve3(const Eigen::Matrix3d& A, const Eigen::Vector3d& b) {
  // The lower triangle, m[i][j] for j ≤ i, as Eigen's in-place factorization holds it.
  double m[3][3] = {{A(0, 0), 0.0, 0.0}, {A(1, 0), A(1, 1), 0.0}, {A(2, 0), A(2, 1), A(2, 2)}};
  int t[3];
  for (int k = 0; k < 3; ++k) {
    // The largest |diagonal| of the trailing block, the first of equals.
    int big = k;
    for (int i = k + 1; i < 3; ++i)
      if (std::abs(m[i][i]) > std::abs(m[big][big])) big = i;
    t[k] = big;
    if (big != k) {  // the symmetric swap of k and big on the lower triangle
      for (int j = 0; j < k; ++j) std::swap(m[k][j], m[big][j]);
      for (int i = big + 1; i < 3; ++i) std::swap(m[i][k], m[i][big]);
      std::swap(m[k][k], m[big][big]);
      for (int i = k + 1; i < big; ++i) std::swap(m[i][k], m[big][i]);
    }
    if (k > 0) {
      double temp[2];
      for (int j = 0; j < k; ++j) temp[j] = m[j][j] * m[k][j];
      m[k][k] -= k == 1 ? m[k][0] * temp[0] : m[k][0] * temp[0] + m[k][1] * temp[1];
      for (int i = k + 1; i < 3; ++i) m[i][k] -= m[i][0] * temp[0];  // k = 1 only
    }
    const double d = m[k][k];
    if (!(d > 0.0) || !std::isfinite(d)) return A.ldlt().solve(b);
    for (int i = k + 1; i < 3; ++i) m[i][k] /= d;
  }
  double x[3] = {b(0), b(1), b(2)};
  for (int k = 0; k < 3; ++k) std::swap(x[k], x[t[k]]);
  x[1] -= m[1][0] * x[0];
  x[2] -= m[2][0] * x[0] + m[2][1] * x[1];
  constexpr double tiny = std::numeric_limits<double>::min();
  for (int i = 0; i < 3; ++i) x[i] = std::abs(m[i][i]) > tiny ? x[i] / m[i][i] : 0.0;
  x[1] -= m[2][1] * x[2];
  x[0] -= m[1][0] * x[1] + m[2][0] * x[2];
  for (int k = 2; k >= 0; --k) std::swap(x[k], x[t[k]]);
  return {x[0], x[1], x[2]};
}

}  // namespace relsafe
