#pragma once
/// @file observability.hpp
/// Snapshot observability of the relative pose from UWB ranges: the information matrix
/// I(x) = H(x)ᵀ V⁻¹ H(x) built from the EKF's own measurement Jacobian H = relative_range_jacobian (4.28),
/// its spectrum, condition number and numerical rank, and maps of them over a grid of relative poses.
///
/// Conventions (docs/observability.md):
/// - x = [p_12^1; ψ_12]: robot 2's position in robot 1's frame (m) and the relative heading (rad in
///   RelState; grids give ψ in degrees so that the quarter turns 0°, 90°, 180°, 270° are exact).
/// - V = σ² I with σ² = NoiseModel::variance() of the parameter set's sensors.range_noise (uniform
///   half-width w: w²/3; Gaussian σ: σ²). A noise of kind `none` has no variance: unit variance is used
///   and reported (`RangeVariance::unit_fallback`); condition numbers and ranks do not depend on σ².
/// - Eigenvalues λ1 ≤ λ2 ≤ λ3 of I, in the mixed units of the state (m⁻², m⁻¹rad⁻¹, rad⁻²): λ1 is the
///   information in the least-informed direction, 1/√λ1 the Cramér–Rao bound of the error's standard
///   deviation along it. `crlb_position` = √tr[(I⁻¹)_pp] (m) is the bound on the RMS position error from
///   one snapshot of ranges, heading unknown.
/// - Numerical rank: the number of λ_i > τ λ3 (τ = rank tolerance, default 1e-12, i.e. singular values
///   of V^{-1/2}H below 10⁻⁶ σ_max count as zero); reported with every result.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "relsafe/sim/params.hpp"
#include "relsafe/core/range_model.hpp"

namespace relsafe::verify {

inline constexpr double kDefaultRankTolerance = 1e-12;

/// Eigenvalues of a symmetric positive semidefinite 3×3 information matrix, ascending.
struct InformationSpectrum {
  std::array<double, 3> eig{};  ///< λ1 ≤ λ2 ≤ λ3, clamped at 0 (the matrix is PSD; negatives are rounding)
  double crlb_position = 0.0;   ///< √tr[(I⁻¹)_pp] in m; +∞ when I is singular

  double lambda_min() const { return eig[0]; }
  double lambda_max() const { return eig[2]; }
  /// κ = λ3 / λ1; +∞ when λ1 = 0 (and 1 for the zero matrix, which has rank 0).
  double condition() const {
    if (eig[2] <= 0.0) return 1.0;
    return eig[0] > 0.0 ? eig[2] / eig[0] : std::numeric_limits<double>::infinity();
  }
  /// #{i : λ_i > tol · λ3}.
  int rank(double rel_tol = kDefaultRankTolerance) const {
    if (!(eig[2] > 0.0)) return 0;
    int r = 0;
    for (double l : eig) r += l > rel_tol * eig[2] ? 1 : 0;
    return r;
  }
};

/// The range-noise variance σ² of V = σ² I, and where it came from.
struct RangeVariance {
  double value = 1.0;
  bool unit_fallback = false;  ///< true when the noise model is `none` (σ² = 1 used)
  std::string description;     ///< e.g. "uniform half-width 0.5 -> sigma^2 = w^2/3 = 0.0833333"
};

/// σ² from the parameter set's range-noise model (see the file comment for `none`).
RangeVariance range_variance(const NoiseModel& range_noise);

/// I = Hᵀ V⁻¹ H at x, V = range_variance · I, H = relative_range_jacobian(x, layout) (4.28).
Mat3 information_matrix(const RelState& x, const TagLayout& layout, double range_variance);

/// Spectrum of Hᵀ H / range_variance for any stack of Jacobian rows H (m × 3, m ≤ kMaxRanges).
/// Closed form (trigonometric method on the 3×3 matrix) corrected so that the smallest eigenvalue is
/// accurate near rank loss: det(HᵀH) is taken from a Gram–Schmidt factorization of H, not from HᵀH.
/// Absolute error about 1e-15 λ3 in each eigenvalue, better for λ1 near rank loss; no allocation.
InformationSpectrum information_spectrum(const RangeJacobian& H, double range_variance);

/// Spectrum of the information at x (= information_spectrum(relative_range_jacobian(x, layout), σ²)).
InformationSpectrum information_spectrum_at(const RelState& x, const TagLayout& layout, double range_variance);

/// Spectrum of a symmetric PSD 3×3 matrix by Eigen's iterative self-adjoint solver (accurate to
/// about 1e-15 λ3 for every eigenvalue); for the Gramian and as a test oracle. crlb_position from W⁻¹.
InformationSpectrum symmetric_spectrum(const Mat3& W);

/// R(ψ) for ψ in degrees, exact at multiples of 90° (ψ = 180° gives exactly −I): the angle is reduced
/// exactly to a quarter turn plus a remainder in [−45°, 45°], whose rotation is core's rotation().
Mat2 rotation_degrees(double psi_deg);

/// The identity behind the map kernel: the ranges (3.7) and the Jacobian (4.28) depend on ψ only through
/// the rotated tag positions R(ψ) r_m, since R(ψ)[1]× = [1]× R(ψ). So H(p, ψ; r) = H(p, 0; R(ψ) r) and a
/// map can rotate the other robot's tags once per heading slice.
TagLayout rotate_other_tags(const TagLayout& layout, const Mat2& R);

// ---------------------------------------------------------------------------------------------
// Grids and maps

/// One grid axis: n values lo, ..., hi evenly spaced (value i = (lo (n−1−i) + hi i) / (n−1), so the
/// end points and a symmetric midpoint are exact), or the single value lo when n = 1.
struct GridAxis {
  double lo = 0.0;
  double hi = 0.0;
  int n = 1;
  double at(int i) const {
    if (n <= 1) return lo;
    const double a = static_cast<double>(n - 1 - i), b = static_cast<double>(i);
    return (lo * a + hi * b) / static_cast<double>(n - 1);
  }
};

/// x and y of p_12^1 in m, ψ_12 in degrees.
struct MapGrid {
  GridAxis x{-4.0, 4.0, 161};
  GridAxis y{-4.0, 4.0, 161};
  GridAxis psi_deg{0.0, 315.0, 8};
  std::size_t size() const {
    return static_cast<std::size_t>(x.n) * static_cast<std::size_t>(y.n) * static_cast<std::size_t>(psi_deg.n);
  }
  /// Cell index of (i over x, j over y, s over ψ): x fastest, then y, then ψ.
  std::size_t index(int i, int j, int s) const {
    return (static_cast<std::size_t>(s) * static_cast<std::size_t>(y.n) + static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(x.n) +
           static_cast<std::size_t>(i);
  }
};

inline constexpr std::size_t kMaxMapPoses = 20'000'000;

/// Parses a grid specification "x=LO:HI:N,y=LO:HI:N,psi=LO:HI:N" (any subset, any order; an axis may
/// be a single value "psi=90"); axes not named keep `defaults`. ψ in degrees. Throws
/// InputError("--grid", axis, expected) on a malformed spec, N < 1, LO > HI, N > 1 with LO = HI,
/// more than 20001 points on an axis or more than kMaxMapPoses poses.
MapGrid parse_grid_spec(const std::string& spec, const MapGrid& defaults = MapGrid{});
/// The spec string of a grid (round-trips through parse_grid_spec).
std::string format_grid_spec(const MapGrid& grid);

struct MapOptions {
  int threads = 0;  ///< 0: hardware concurrency; results do not depend on it
  double rank_tolerance = kDefaultRankTolerance;
};

/// The observability map: one entry per grid cell (MapGrid::index), structure of arrays.
struct ObservabilityMap {
  MapGrid grid;
  TagLayout layout;
  double range_variance = 1.0;
  double rank_tolerance = kDefaultRankTolerance;
  std::vector<double> lambda1, lambda2, lambda3;  ///< eigenvalues of I, ascending
  std::vector<double> crlb_position;              ///< m
  std::vector<std::uint8_t> rank;                 ///< numerical rank at rank_tolerance
  std::vector<std::uint8_t> flags;                ///< DegeneracyFlag bits (degeneracy.hpp), exact

  double condition(std::size_t k) const {
    if (lambda3[k] <= 0.0) return 1.0;
    return lambda1[k] > 0.0 ? lambda3[k] / lambda1[k] : std::numeric_limits<double>::infinity();
  }
  RelState pose(std::size_t k) const;  ///< (x, y, ψ in rad) of cell k
};

/// Computes the map of `layout` over `grid`: per heading slice the other robot's tags are rotated once
/// (rotation_degrees), then every pose calls relative_range_jacobian, information_spectrum and the
/// exact tag-geometry predicates (degeneracy.hpp) on the same double coordinates. Rows (ψ, y) are
/// shared among threads; every cell is computed independently, so the result is bit-identical for any
/// thread count.
ObservabilityMap compute_observability_map(const TagLayout& layout, double range_variance, const MapGrid& grid,
                                           const MapOptions& opt = {});
/// The same into `out`, reusing its storage (no allocation when it already holds a map of that size).
void compute_observability_map(const TagLayout& layout, double range_variance, const MapGrid& grid,
                               const MapOptions& opt, ObservabilityMap& out);

/// Per (x, y): the worst case over the sampled headings.
struct WorstOverHeading {
  int nx = 0, ny = 0;
  std::vector<double> lambda1;        ///< min over ψ of λ1
  std::vector<double> condition;      ///< max over ψ of κ
  std::vector<double> crlb_position;  ///< max over ψ
  std::vector<std::uint8_t> rank;     ///< min over ψ
  std::vector<std::uint8_t> flags;    ///< union over ψ
  std::vector<int> worst_slice;       ///< slice index attaining min λ1 (first one on ties)
};
WorstOverHeading worst_over_heading(const ObservabilityMap& map);

/// Summary statistics of a map over the cells with r_min ≤ ‖p‖ ≤ r_max (the analysis region outside the
/// collision disc, typically 2R ≤ ‖p‖ ≤ rho_max).
struct MapStatistics {
  std::size_t cells = 0;                                               ///< cells in the region
  std::size_t rank_deficient = 0;                                      ///< numerical rank < 3
  std::size_t all_collinear = 0, three_collinear = 0, coincident = 0;  ///< exact flags
  double min_lambda1 = 0.0;                                            ///< worst information
  std::size_t argmin = 0;                                              ///< cell of min_lambda1 (first on ties)
  double median_lambda1 = 0.0;
  double median_crlb_position = 0.0;
  double p95_crlb_position = 0.0;  ///< 95th percentile (may be +∞)
  double max_condition = 0.0;
};
/// With `slice` ≥ 0, over that heading slice only (ψ = grid.psi_deg.at(slice)); the cells of all slices otherwise.
MapStatistics map_statistics(const ObservabilityMap& map, double r_min, double r_max, int slice = -1);

}  // namespace relsafe::verify
