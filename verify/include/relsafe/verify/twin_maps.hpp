#pragma once
/// @file twin_maps.hpp
/// Maps of the mirror-twin ambiguity of a tag layout (core/mirror_twin.hpp, docs/trust.md), beside the
/// observability maps of observability.hpp and on the same grids:
///
/// - twin distance: at each relative pose x = (p, ψ), how far its twin x' (same noiseless ranges) is:
///   ‖p − p'‖ (m) and |ψ − ψ'| (rad). An estimator that settles on the twin makes an error of that size,
///   which no local rank test sees: the information matrix at x is full rank.
/// - separation time: with known constant inputs (`TwinMotion`), both robots move from x and, as a
///   competing hypothesis, from x' (the same body twists applied to the twin); the expected log-likelihood
///   ratio of the ranges up to step k is
///       D_k = Σ_{j ≤ k} ‖d(x_j) − d(x'_j)‖² / (2σ²),
///   the Kullback–Leibler divergence between the two hypotheses' range sequences (noise-free, process
///   noise ignored). The separation time is the first t_k with D_k ≥ threshold (default ln 99: an
///   even prior reaches 99 : 1 on average), +∞ when not within the horizon. It is optimistic: an EKF in
///   the wrong basin partly follows the ranges, so real separation takes longer.
///   Motion along the own tag line without rotation never separates (the twin moves identically).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "relsafe/core/mirror_twin.hpp"
#include "relsafe/core/se2.hpp"
#include "relsafe/verify/observability.hpp"

namespace relsafe::verify {

struct TwinDistanceMap {
  MapGrid grid;
  TagLayout layout;
  TwinStructure twin;                     ///< the tag lines, or why there is no twin
  std::vector<double> position_distance;  ///< ‖p − p'‖ per cell (MapGrid::index); 0 everywhere when no twin
  std::vector<double> heading_distance;   ///< |wrap(ψ − ψ')| per cell
};
/// Rows (ψ, y) are shared among threads; bit-identical for any thread count.
TwinDistanceMap compute_twin_distance_map(const TagLayout& layout, const MapGrid& grid, int threads = 0);

/// Known constant body twists of the estimating robot and of the other robot.
struct TwinMotion {
  Twist2 u_self{Vec2(0.0, 0.2), 0.0};  ///< default: 0.2 m/s across its own tag line (the body y axis)
  Twist2 u_other{};
  double Ts = 0.25;                     ///< s, one range measurement per step
  double horizon = 30.0;                ///< s
  double threshold = 4.59511985013459;  ///< ln 99
};

/// D_k for k = 0 .. horizon/Ts (entry k at t = k Ts) from the relative pose x0: robot 1 starts at the
/// origin of the fixed frame, robot 2 at x0 (truth) or at its twin (hypothesis); the poses are integrated
/// exactly (integrate_pose) under the constant twists. Empty when the layout has no twin.
std::vector<double> twin_separation_llr(const RelState& x0, const TagLayout& layout, double range_variance,
                                        const TwinMotion& motion);
/// First t with D ≥ threshold; +∞ if never within the horizon (or no twin).
double twin_separation_time(const RelState& x0, const TagLayout& layout, double range_variance,
                            const TwinMotion& motion);

struct SeparationTimeMap {
  MapGrid grid;
  TwinMotion motion;
  double range_variance = 1.0;
  std::vector<double> time;            ///< s per cell; +∞: not separated within the horizon
  std::vector<double> llr_at_horizon;  ///< D at the horizon
};
SeparationTimeMap compute_separation_time_map(const TagLayout& layout, double range_variance, const MapGrid& grid,
                                              const TwinMotion& motion, int threads = 0);

/// Per (x, y) over the headings: the smallest twin distance and the largest separation time (worst cases).
struct TwinWorstOverHeading {
  int nx = 0, ny = 0;
  std::vector<double> min_position_distance;
  std::vector<double> max_separation_time;  ///< empty unless a separation map was given
};
TwinWorstOverHeading twin_worst_over_heading(const TwinDistanceMap& d, const SeparationTimeMap* s = nullptr);

/// Summary over the cells with r_min ≤ ‖p‖ ≤ r_max.
struct TwinMapStatistics {
  std::size_t cells = 0;
  double median_position_distance = 0.0;
  double max_position_distance = 0.0;
  std::size_t separation_cells = 0;
  std::size_t never_separated = 0;      ///< separation time +∞ within the horizon
  double median_separation_time = 0.0;  ///< over the separated cells (+∞ if none)
  double max_finite_separation_time = 0.0;
};
TwinMapStatistics twin_map_statistics(const TwinDistanceMap& d, const SeparationTimeMap* s, double r_min, double r_max);

/// The grid with x and y thinned to at most `max_points` points each (same end points), for the costlier
/// separation map.
MapGrid thinned_grid(const MapGrid& grid, int max_points);

}  // namespace relsafe::verify
