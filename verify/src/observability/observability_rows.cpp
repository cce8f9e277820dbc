// The vectorized part of the observability map (see observability_rows.hpp for why it is a separate
// translation unit with its own compile options).
#include "observability_rows.hpp"

#include "observability_kernel.hpp"

#if defined(__GNUC__)
#define RELSAFE_FLATTEN [[gnu::flatten]]
#else
#define RELSAFE_FLATTEN
#endif
// Wider vectors where the CPU has them, chosen at load time (GNU ifunc). The clones compute the same
// IEEE operations in the same order — this file is compiled with -ffp-contract=off, so no multiply–add
// is fused — and so every clone gives the same bits.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__gnu_linux__)
#define RELSAFE_TARGET_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define RELSAFE_TARGET_CLONES
#endif

namespace relsafe::verify::detail {
namespace {

/// What a row (fixed y, one heading slice) needs per range k = (n, m) of the slice's rotated layout at
/// heading 0, for core's Jacobian row (4.28) at (x_i, y): the lever arm is ((x_i + Rr_x) − r_nx,
/// (y + Rr_y) − r_ny), R r_m and w = R [1]_× r_m with R = R(0), evaluated as relative_range_jacobian
/// evaluates them, so that the map's cells are the pointwise functions' to the last bit.
struct RowGeometry {
  double Rr_x[kMaxRanges], r_nx[kMaxRanges], ly[kMaxRanges], wx[kMaxRanges], wy[kMaxRanges];
};

RowGeometry row_geometry(const TagLayout& L, double y) {
  RowGeometry g;
  const Mat2 R = rotation(0.0);
  for (int m = 0; m < L.other.cols(); ++m) {
    const Vec2 Rr_m = R * L.other.col(m);
    const Vec2 w = R * unit_skew() * L.other.col(m);
    for (int n = 0; n < L.self.cols(); ++n) {
      const int k = L.range_index(n, m);
      g.Rr_x[k] = Rr_m(0);
      g.r_nx[k] = L.self(0, n);
      g.ly[k] = (y + Rr_m(1)) - L.self(1, n);
      g.wx[k] = w(0);
      g.wy[k] = w(1);
    }
  }
  return g;
}

/// Jacobian (4.28), Gram invariants and spectrum of every cell of a row with M = N_self · N_other
/// ranges. Everything is inlined and branch-free, so the loop over cells vectorizes; the arithmetic is
/// that of gram_spectrum(relative_range_jacobian(·)), operation for operation.
template <int M>
RELSAFE_TARGET_CLONES RELSAFE_FLATTEN void row_spectra(const RowGeometry& g, const double* __restrict xs, int nx,
                                                       double variance, double inv_variance, RowOutput out) {
  double* __restrict lambda1 = out.lambda1;
  double* __restrict lambda2 = out.lambda2;
  double* __restrict lambda3 = out.lambda3;
  double* __restrict crlb = out.crlb;
  for (int i = 0; i < nx; ++i) {
    double H[M][3];
    RELSAFE_UNROLL for (int k = 0; k < M; ++k)
        range_jacobian_row((xs[i] + g.Rr_x[k]) - g.r_nx[k], g.ly[k], g.wx[k], g.wy[k], H[k][0], H[k][1], H[k][2]);
    const auto rows = [&H](int k, int c) { return H[k][c]; };
    const InformationSpectrum sp = spectrum_from_invariants(gram_invariants_fixed<M>(rows), variance, inv_variance);
    lambda1[i] = sp.eig[0];
    lambda2[i] = sp.eig[1];
    lambda3[i] = sp.eig[2];
    crlb[i] = sp.crlb_position;
  }
}

/// The same for any number of ranges, one pose at a time (a layout with a single range).
RELSAFE_FLATTEN void row_spectra_any(const TagLayout& L, const double* xs, int nx, double y, double variance,
                                     double inv_variance, RowOutput out) {
  for (int i = 0; i < nx; ++i) {
    const InformationSpectrum sp = spectrum_from_invariants(
        gram_invariants(relative_range_jacobian(RelState(xs[i], y, 0.0), L)), variance, inv_variance);
    out.lambda1[i] = sp.eig[0];
    out.lambda2[i] = sp.eig[1];
    out.lambda3[i] = sp.eig[2];
    out.crlb[i] = sp.crlb_position;
  }
}

}  // namespace

void row_spectra(const TagLayout& L, const double* xs, int nx, double y, double variance, double inv_variance,
                 RowOutput out) {
  const RowGeometry g = row_geometry(L, y);
  switch (L.num_ranges()) {
    case 2: return row_spectra<2>(g, xs, nx, variance, inv_variance, out);
    case 3: return row_spectra<3>(g, xs, nx, variance, inv_variance, out);
    case 4: return row_spectra<4>(g, xs, nx, variance, inv_variance, out);
    case 5: return row_spectra<5>(g, xs, nx, variance, inv_variance, out);
    case 6: return row_spectra<6>(g, xs, nx, variance, inv_variance, out);
    case 8: return row_spectra<8>(g, xs, nx, variance, inv_variance, out);
    case 9: return row_spectra<9>(g, xs, nx, variance, inv_variance, out);
    case 12: return row_spectra<12>(g, xs, nx, variance, inv_variance, out);
    case 16: return row_spectra<16>(g, xs, nx, variance, inv_variance, out);
    case 36: return row_spectra<36>(g, xs, nx, variance, inv_variance, out);  // 6 + 6 tags (hexagons)
    case 64: return row_spectra<64>(g, xs, nx, variance, inv_variance, out);  // 8 + 8 tags
    default: return row_spectra_any(L, xs, nx, y, variance, inv_variance, out);
  }
}

}  // namespace relsafe::verify::detail
