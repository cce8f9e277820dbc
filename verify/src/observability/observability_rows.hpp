#pragma once
// Internal: the vectorized part of the observability map — per row of poses (fixed y, one heading
// slice), core's Jacobian rows (4.28), the Gram invariants and the closed-form spectrum.
//
// It lives in its own translation unit, without CGAL, because it is compiled without -frounding-math
// (which CGAL's interval filters need and which makes sqrt an opaque call that stops vectorization),
// with -fno-math-errno and -fno-trapping-math, and with -ffp-contract=off (verify/CMakeLists.txt).
// None changes a result: the map runs in the default rounding mode with no FP trap enabled, sqrt is
// correctly rounded either way, and no multiply–add is fused.
#include "relsafe/core/range_model.hpp"

namespace relsafe::verify::detail {

/// Where a row's results go: one entry per cell of the row, in distinct arrays.
struct RowOutput {
  double* lambda1;
  double* lambda2;
  double* lambda3;
  double* crlb;
};

/// λ1 ≤ λ2 ≤ λ3 of Hᵀ H / variance and the position CRLB at the poses (xs[i], y, 0) of the layout L
/// (the slice's layout with the other robot's tags already rotated), i < nx; the values are those of
/// information_spectrum_at(RelState(xs[i], y, 0), L, variance), to the last bit.
void row_spectra(const TagLayout& L, const double* xs, int nx, double y, double variance, double inv_variance,
                 RowOutput out);

}  // namespace relsafe::verify::detail
