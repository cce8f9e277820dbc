#pragma once
// Internal: the per-pose kernel of the observability map (inline, allocation-free), shared by
// observability.cpp (public API), observability_rows.cpp (the maps' vectorized rows),
// observability_gramian.cpp and sensor_geometry*.cpp (search).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "relsafe/core/range_model.hpp"
#include "relsafe/verify/observability.hpp"

// Complete unrolling of the short fixed-count loops below (a constant count after inlining), so that
// the map's loop over poses around them vectorizes.
#if defined(__GNUC__) && !defined(__clang__)
#define RELSAFE_UNROLL _Pragma("GCC unroll 16")
#else
#define RELSAFE_UNROLL
#endif

namespace relsafe::verify::detail {

/// The invariants of A = HᵀH the spectrum is computed from.
struct GramInvariants {
  double a00, a01, a02, a11, a12, a22;  ///< A
  double det;                           ///< det A (Gram–Schmidt)
  double c1;                            ///< sum of the principal 2×2 minors (Gram–Schmidt)
  double cof_pp;                        ///< minor(1,2) + minor(0,2) = cofactors of A_00 and A_11
};

/// The invariants of A = HᵀH for H with m rows. det A and the principal 2×2 minors come from H, not
/// from the formed A, so that they stay accurate where A's entries cancel (near rank loss):
/// - m ≤ 6: Cauchy–Binet, minor(a, b) = Σ_{i<j} (2×2 minor of H on rows i, j, columns a, b)² and
///   det A = Σ_{i<j<k} (3×3 minor of H on rows i, j, k)² — division-free sums of squares;
/// - m > 6: Gram–Schmidt on H's columns, det A = ‖h0‖² ‖h1⊥‖² ‖h2⊥⊥‖², minor(i, j) = ‖h_i‖² ‖h_j ⊥ h_i‖².
template <int M, class Rows>
inline void cauchy_binet_minors(const Rows& H, double& det, double& M01, double& M02, double& M12) {
  // M is a compile-time constant so that the loops unroll and m12 lives in registers; the operations
  // and their order are those of a run-time m.
  double m12[M][M];  // 2×2 minors on columns (1, 2), for the 3×3 minors
  RELSAFE_UNROLL for (int i = 0; i < M; ++i) RELSAFE_UNROLL for (int j = i + 1; j < M; ++j) {
    const double d01 = H(i, 0) * H(j, 1) - H(j, 0) * H(i, 1);
    const double d02 = H(i, 0) * H(j, 2) - H(j, 0) * H(i, 2);
    const double d12 = H(i, 1) * H(j, 2) - H(j, 1) * H(i, 2);
    m12[i][j] = d12;
    M01 += d01 * d01;
    M02 += d02 * d02;
    M12 += d12 * d12;
  }
  RELSAFE_UNROLL for (int i = 0; i < M; ++i) RELSAFE_UNROLL for (int j = i + 1; j < M; ++j)
      RELSAFE_UNROLL for (int k = j + 1; k < M; ++k) {
    const double d = H(i, 0) * m12[j][k] - H(j, 0) * m12[i][k] + H(k, 0) * m12[i][j];
    det += d * d;
  }
}

/// The m > 6 branch of gram_invariants: Gram–Schmidt on H's columns h0, h1, h2 (m rows, m ≤ Cap ≤
/// kMaxRanges), given the entries of A. Selects instead of branches (a quotient by a zero norm is computed
/// and not used), so that it vectorizes when m is a compile-time constant (then Cap = m: the scratch
/// columns are as long as H, not kMaxRanges).
template <int Cap, class Rows>
inline void gram_schmidt_minors(const Rows& H, int m, const GramInvariants& A, double& det, double& M01, double& M02,
                                double& M12) {
  static_assert(Cap >= 1 && Cap <= kMaxRanges);
  const double a00 = A.a00, a01 = A.a01, a02 = A.a02, a11 = A.a11, a12 = A.a12;
  double r1[Cap] = {}, r2[Cap] = {};
  double n1 = 0.0, n2p = 0.0, k2 = 0.0, d12 = 0.0;
  const double q01 = a01 / a00, q02 = a02 / a00, q12 = a12 / a11;
  const double f1 = a00 > 0.0 ? q01 : 0.0, f2 = a00 > 0.0 ? q02 : 0.0;
  const double g = a11 > 0.0 ? q12 : 0.0;
  RELSAFE_UNROLL for (int k = 0; k < m; ++k) {
    const double h0 = H(k, 0), h1 = H(k, 1), h2 = H(k, 2);
    r1[k] = h1 - f1 * h0;          // h1 ⊥ h0
    r2[k] = h2 - f2 * h0;          // h2 ⊥ h0
    const double t = h2 - g * h1;  // h2 ⊥ h1
    n1 += r1[k] * r1[k];
    n2p += r2[k] * r2[k];
    d12 += r1[k] * r2[k];
    k2 += t * t;
  }
  const double fq = d12 / n1;
  const double f = n1 > 0.0 ? fq : 0.0;
  double n2 = 0.0;
  RELSAFE_UNROLL for (int k = 0; k < m; ++k) {
    const double r = r2[k] - f * r1[k];
    n2 += r * r;
  }
  const double a00n1 = a00 * n1, a00n2p = a00 * n2p, det_full = a00 * n1 * n2;
  M01 = a00 > 0.0 ? a00n1 : 0.0;
  M02 = a00 > 0.0 ? a00n2p : 0.0;
  det = a00 > 0.0 && n1 > 0.0 ? det_full : 0.0;
  M12 = a11 * k2;
}

/// The entries of A = HᵀH, summed over the rows in order.
template <class Rows>
inline void gram_entries(const Rows& H, int m, GramInvariants& G) {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;
  RELSAFE_UNROLL for (int k = 0; k < m; ++k) {
    const double h0 = H(k, 0), h1 = H(k, 1), h2 = H(k, 2);
    a00 += h0 * h0;
    a01 += h0 * h1;
    a02 += h0 * h2;
    a11 += h1 * h1;
    a12 += h1 * h2;
    a22 += h2 * h2;
  }
  G.a00 = a00, G.a01 = a01, G.a02 = a02, G.a11 = a11, G.a12 = a12, G.a22 = a22;
}

/// gram_invariants for a compile-time row count 2 ≤ M ≤ kMaxRanges: the same operations in the same
/// order as gram_invariants(H) with H.rows() = M. Branch-free, for the map's vectorized rows.
template <int M, class Rows>
inline GramInvariants gram_invariants_fixed(const Rows& H) {
  static_assert(M >= 2 && M <= kMaxRanges);
  GramInvariants G;
  gram_entries(H, M, G);
  double det = 0.0, M01 = 0.0, M02 = 0.0, M12 = 0.0;
  if constexpr (M <= 6) cauchy_binet_minors<M>(H, det, M01, M02, M12);
  else gram_schmidt_minors<M>(H, M, G, det, M01, M02, M12);
  G.det = det;
  G.c1 = M01 + M02 + M12;
  G.cof_pp = M12 + M02;
  return G;
}

inline GramInvariants gram_invariants(const RangeJacobian& H) {
  const int m = static_cast<int>(H.rows());
  if (m >= 2 && m <= 6) {
    // Dispatch on m (constant over a map, so the branch is predicted) to an unrolled evaluation.
    switch (m) {
      case 2: return gram_invariants_fixed<2>(H);
      case 3: return gram_invariants_fixed<3>(H);
      case 4: return gram_invariants_fixed<4>(H);
      case 5: return gram_invariants_fixed<5>(H);
      default: return gram_invariants_fixed<6>(H);
    }
  }
  GramInvariants G;
  gram_entries(H, m, G);
  double det = 0.0, M01 = 0.0, M02 = 0.0, M12 = 0.0;  // m ≤ 1: no pair of rows, every minor is 0
  if (m > 6) gram_schmidt_minors<kMaxRanges>(H, m, G, det, M01, M02, M12);
  G.det = det;
  G.c1 = M01 + M02 + M12;
  G.cof_pp = M12 + M02;
  return G;
}

/// std::max, std::min and std::clamp by value (the same results: max(a, b) = a < b ? b : a, ...):
/// the reference-returning std versions keep the loop over poses from being if-converted.
inline double max_of(double a, double b) { return a < b ? b : a; }
inline double min_of(double a, double b) { return b < a ? b : a; }
inline double clamp_to(double v, double lo, double hi) { return v < lo ? lo : (hi < v ? hi : v); }

/// c = cos(acos(x) / 3) for x ∈ [0, 1] without libm: c is the root in [cos π/6, 1] of the Chebyshev
/// relation T3(c) = 4c³ − 3c = x, on which T3' = 12c² − 3 ≥ 6, so c(x) is analytic on [0, 1] (its
/// nearest singularity is the branch point x = −1) and well conditioned (|dc/dx| ≤ 1/6).
/// A degree-8 Chebyshev interpolant on [0, 1], in monomial form (|error| ≤ 1.6e-9), then one Newton
/// step on T3(c) − x (error → (T3''/2T3') e² ≤ 1.7 e² < 1e-17, below rounding; the step itself is
/// evaluated to a few ulps since T3(c) − x is small and T3' ≥ 6). Measured against
/// std::cos(std::acos(x) / 3) on 2·10⁶ points of [0, 1]: ≤ 2 ulps (test
/// InformationSpectrum.CosAcosThirdMatchesLibm). No libm call and no branch.
inline double cos_acos_third(double x) {
  constexpr double k0 = 0.86602540536778871, k1 = 0.16666639962373406, k2 = -0.048105021730605713,
                   k3 = 0.024608831952312338, k4 = -0.015124763181894263, k5 = 0.0094200745948409548,
                   k6 = -0.0049725681778056696, k7 = 0.0017909605608110724, k8 = -0.00030932018887597224;
  const double x2 = x * x, x4 = x2 * x2;  // Estrin: short dependency chains
  const double p01 = k0 + k1 * x, p23 = k2 + k3 * x, p45 = k4 + k5 * x, p67 = k6 + k7 * x;
  const double c0 = (p01 + p23 * x2) + x4 * ((p45 + p67 * x2) + x4 * k8);
  const double c02 = c0 * c0;
  return c0 - (c0 * (4.0 * c02 - 3.0) - x) / (12.0 * c02 - 3.0);
}

/// Spectrum of A / variance from its invariants (see gram_spectrum); inv_variance = 1 / variance.
///
/// With A = qI + pB (q = tr/3, p² = ‖A − qI‖²_F / 6) the eigenvalues are q + 2p cos(φ + 2πk/3),
/// φ = acos(det B / 2) / 3 ∈ [0, π/3]. The one far from the other two is computed from
/// c = cos(acos(|r|) / 3) ∈ [cos π/6, 1], r = det B / 2, where the formula is well conditioned:
/// λ3 = q + 2pc when r ≥ 0, λ1 = q − 2pc when r < 0. c comes from cos_acos_third (polynomial +
/// Newton, no libm call). The other two are the roots of t² − S t + P from the isolated one and the
/// invariants (see gram_spectrum); the larger root by the formula, the smaller as P / larger. Both
/// cases are evaluated without a data-dependent branch (selects only).
inline InformationSpectrum spectrum_from_invariants(const GramInvariants& G, double variance, double inv_variance) {
  const double a00 = G.a00, a01 = G.a01, a02 = G.a02, a11 = G.a11, a12 = G.a12, a22 = G.a22;
  const double det = G.det, c1 = G.c1;
  const double tr = a00 + a11 + a22;
  const double q = tr / 3.0;
  const double b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  const double p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * (a01 * a01 + a02 * a02 + a12 * a12)) / 6.0;
  // Evaluated without a branch, so that a loop of it over poses vectorizes: where p2 = 0 (A = qI) the
  // quotients below are NaN and the final selects take q instead.
  const bool scalar_matrix = !(p2 > 0.0);
  const double p = std::sqrt(p2);
  const double detB = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02);
  const double r = clamp_to(detB / (2.0 * p2 * p), -1.0, 1.0);
  const double c2p = 2.0 * p * cos_acos_third(std::abs(r));
  const bool top = r >= 0.0;
  // r ≥ 0, λ3 = q + 2pc isolated (> 0 since c > 0): λ1 λ2 = det / λ3, λ1 + λ2 = (c1 − λ1 λ2) / λ3.
  const double t3 = q + c2p;
  const double inv3 = 1.0 / t3;
  const double P_top = det * inv3;
  const double S_top = max_of(0.0, (c1 - P_top) * inv3);
  // r < 0, λ1 = q − 2pc isolated: λ2 + λ3 = tr − λ1, λ2 λ3 = c1 − λ1 (λ2 + λ3); then λ1 = det / (λ2 λ3).
  const double t1 = q - c2p;
  const double S_bot = tr - t1;
  const double P_bot = max_of(0.0, c1 - t1 * S_bot);
  const double S = top ? S_top : S_bot, P = top ? P_top : P_bot;
  const double big = 0.5 * (S + std::sqrt(max_of(0.0, S * S - 4.0 * P)));
  // Divisions by max(·, DBL_MIN), so that they need no branch, and the quotient replaced by 0 when
  // the divisor is 0 (as in a branch "divisor > 0 ? n / d : 0").
  constexpr double kTiny = std::numeric_limits<double>::min();
  const double small_q = P / max_of(big, kTiny), l1_bot_q = det / max_of(P_bot, kTiny);
  const double small = big > 0.0 ? small_q : 0.0;
  const double l1_bot = P_bot > 0.0 ? l1_bot_q : 0.0;
  double l3 = scalar_matrix ? q : (top ? t3 : big);
  double l2 = scalar_matrix ? q : (top ? big : small);
  double l1 = scalar_matrix ? q : (top ? small : l1_bot);
  l1 = max_of(l1, 0.0);
  l2 = clamp_to(l2, l1, max_of(l3, l1));
  l3 = max_of(l3, l2);
  InformationSpectrum s;
  s.eig = {l1 * inv_variance, l2 * inv_variance, l3 * inv_variance};
  // tr (I⁻¹)_pp = σ² (C00 + C11) / det A.
  const double crlb = std::sqrt(max_of(0.0, variance * G.cof_pp / det));  // select, not branch (see above)
  s.crlb_position = det > 0.0 ? crlb : std::numeric_limits<double>::infinity();
  return s;
}

inline InformationSpectrum spectrum_from_invariants(const GramInvariants& G, double variance) {
  return spectrum_from_invariants(G, variance, 1.0 / variance);
}

/// Spectrum of Hᵀ H / variance.
///
/// λ's of A = HᵀH by the trigonometric method (A = qI + pB, det B / 2 = cos 3φ), then corrected:
/// the trigonometric method is accurate (≈ eps·λ3) for the eigenvalue far from the other two but
/// only to ≈ √eps·λ3 in the split of a close pair, and a small eigenvalue computed from A itself is
/// only accurate to ≈ eps·λ3. So the close pair is recomputed from its sum and product, using the
/// isolated eigenvalue and the invariants det(A) and c1(A) (sum of principal 2×2 minors), which are
/// taken from a Gram–Schmidt orthogonalization of H's columns rather than from the formed A: they stay
/// accurate near rank loss, so small eigenvalues come out with a small relative error.
inline InformationSpectrum gram_spectrum(const RangeJacobian& H, double variance) {
  return spectrum_from_invariants(gram_invariants(H), variance);
}

}  // namespace relsafe::verify::detail
