#include "relsafe/verify/twin_maps.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "relsafe/core/relative_dynamics.hpp"
#include "relsafe/sim/statistics.hpp"

namespace relsafe::verify {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Runs body(s, j) for every (ψ slice, y row) of the grid on `threads` threads (rows claimed atomically;
/// each cell is computed independently, so the result does not depend on the schedule).
template <class F>
void for_each_row(const MapGrid& grid, int threads, F&& body) {
  const int rows = grid.psi_deg.n * grid.y.n;
  const int n =
      std::max(1, std::min(threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency()), rows));
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int r = next++; r < rows; r = next++) body(r / grid.y.n, r % grid.y.n);
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < n; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

double median_of(std::vector<double> v) { return v.empty() ? kInf : relsafe::quantile(v, 0.5); }

}  // namespace

TwinDistanceMap compute_twin_distance_map(const TagLayout& layout, const MapGrid& grid, int threads) {
  TwinDistanceMap m;
  m.grid = grid;
  m.layout = layout;
  m.twin = twin_structure(layout);
  m.position_distance.assign(grid.size(), 0.0);
  m.heading_distance.assign(grid.size(), 0.0);
  if (!m.twin.exists()) return m;
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  for_each_row(grid, threads, [&](int s, int j) {
    for (int i = 0; i < grid.x.n; ++i) {
      const std::size_t k = grid.index(i, j, s);
      const RelState x(grid.x.at(i), grid.y.at(j), wrap_angle(grid.psi_deg.at(s) * kDegToRad));
      const RelState t = mirror_twin(x, m.twin);
      m.position_distance[k] = (t.head<2>() - x.head<2>()).norm();
      m.heading_distance[k] = std::abs(wrap_angle(t(2) - x(2)));
    }
  });
  return m;
}

std::vector<double> twin_separation_llr(const RelState& x0, const TagLayout& layout, double range_variance,
                                        const TwinMotion& motion) {
  const TwinStructure ts = twin_structure(layout);
  std::vector<double> out;
  if (!ts.exists()) return out;
  const int steps = static_cast<int>(std::floor(motion.horizon / motion.Ts + 1e-9));
  out.reserve(static_cast<std::size_t>(steps) + 1);
  const RelState x0t = mirror_twin(x0, ts);
  // World poses: robot 1 at the origin; robot 2 at x0 (truth) or x0' (hypothesis).
  Pose2 self{};
  Pose2 other{Vec2(x0(0), x0(1)), x0(2)};
  Pose2 other_t{Vec2(x0t(0), x0t(1)), x0t(2)};
  double D = 0.0;
  for (int k = 0; k <= steps; ++k) {
    const RangeVector d = ranges(relative_state(self, other), layout);
    const RangeVector dt = ranges(relative_state(self, other_t), layout);
    D += (d - dt).squaredNorm() / (2.0 * range_variance);
    out.push_back(D);
    self = integrate_pose(self, motion.u_self, motion.Ts);
    other = integrate_pose(other, motion.u_other, motion.Ts);
    other_t = integrate_pose(other_t, motion.u_other, motion.Ts);
  }
  return out;
}

double twin_separation_time(const RelState& x0, const TagLayout& layout, double range_variance,
                            const TwinMotion& motion) {
  const std::vector<double> D = twin_separation_llr(x0, layout, range_variance, motion);
  for (std::size_t k = 0; k < D.size(); ++k)
    if (D[k] >= motion.threshold) return static_cast<double>(k) * motion.Ts;
  return kInf;
}

SeparationTimeMap compute_separation_time_map(const TagLayout& layout, double range_variance, const MapGrid& grid,
                                              const TwinMotion& motion, int threads) {
  SeparationTimeMap m;
  m.grid = grid;
  m.motion = motion;
  m.range_variance = range_variance;
  m.time.assign(grid.size(), kInf);
  m.llr_at_horizon.assign(grid.size(), 0.0);
  if (!twin_structure(layout).exists()) return m;
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  for_each_row(grid, threads, [&](int s, int j) {
    for (int i = 0; i < grid.x.n; ++i) {
      const std::size_t k = grid.index(i, j, s);
      const RelState x(grid.x.at(i), grid.y.at(j), wrap_angle(grid.psi_deg.at(s) * kDegToRad));
      const std::vector<double> D = twin_separation_llr(x, layout, range_variance, motion);
      m.llr_at_horizon[k] = D.empty() ? 0.0 : D.back();
      for (std::size_t q = 0; q < D.size(); ++q)
        if (D[q] >= motion.threshold) {
          m.time[k] = static_cast<double>(q) * motion.Ts;
          break;
        }
    }
  });
  return m;
}

TwinWorstOverHeading twin_worst_over_heading(const TwinDistanceMap& d, const SeparationTimeMap* s) {
  TwinWorstOverHeading w;
  w.nx = d.grid.x.n;
  w.ny = d.grid.y.n;
  const std::size_t cells = static_cast<std::size_t>(w.nx) * static_cast<std::size_t>(w.ny);
  w.min_position_distance.assign(cells, kInf);
  for (int sl = 0; sl < d.grid.psi_deg.n; ++sl)
    for (int j = 0; j < w.ny; ++j)
      for (int i = 0; i < w.nx; ++i) {
        const std::size_t c =
            static_cast<std::size_t>(j) * static_cast<std::size_t>(w.nx) + static_cast<std::size_t>(i);
        w.min_position_distance[c] = std::min(w.min_position_distance[c], d.position_distance[d.grid.index(i, j, sl)]);
      }
  if (s) {
    const int nx = s->grid.x.n, ny = s->grid.y.n;
    w.max_separation_time.assign(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), 0.0);
    for (int sl = 0; sl < s->grid.psi_deg.n; ++sl)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const std::size_t c =
              static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i);
          w.max_separation_time[c] = std::max(w.max_separation_time[c], s->time[s->grid.index(i, j, sl)]);
        }
  }
  return w;
}

TwinMapStatistics twin_map_statistics(const TwinDistanceMap& d, const SeparationTimeMap* s, double r_min,
                                      double r_max) {
  TwinMapStatistics st;
  std::vector<double> dist;
  for (std::size_t k = 0; k < d.position_distance.size(); ++k) {
    const std::size_t per = static_cast<std::size_t>(d.grid.x.n) * static_cast<std::size_t>(d.grid.y.n);
    const std::size_t c = k % per;
    const double r = Vec2(d.grid.x.at(static_cast<int>(c % static_cast<std::size_t>(d.grid.x.n))),
                          d.grid.y.at(static_cast<int>(c / static_cast<std::size_t>(d.grid.x.n))))
                         .norm();
    if (r < r_min || r > r_max) continue;
    ++st.cells;
    dist.push_back(d.position_distance[k]);
    st.max_position_distance = std::max(st.max_position_distance, d.position_distance[k]);
  }
  st.median_position_distance = dist.empty() ? 0.0 : median_of(dist);
  if (s) {
    std::vector<double> times;
    for (int sl = 0; sl < s->grid.psi_deg.n; ++sl)
      for (int j = 0; j < s->grid.y.n; ++j)
        for (int i = 0; i < s->grid.x.n; ++i) {
          const double r = Vec2(s->grid.x.at(i), s->grid.y.at(j)).norm();
          if (r < r_min || r > r_max) continue;
          ++st.separation_cells;
          const double t = s->time[s->grid.index(i, j, sl)];
          if (std::isinf(t)) {
            ++st.never_separated;
          } else {
            times.push_back(t);
            st.max_finite_separation_time = std::max(st.max_finite_separation_time, t);
          }
        }
    st.median_separation_time = median_of(times);
  }
  return st;
}

MapGrid thinned_grid(const MapGrid& grid, int max_points) {
  MapGrid g = grid;
  auto thin = [&](GridAxis a) {
    if (a.n <= max_points || a.n <= 1) return a;
    int stride = (a.n - 1 + max_points - 2) / (max_points - 1);
    while ((a.n - 1) % stride != 0 && stride > 1) --stride;  // keep both end points on the grid
    a.n = (a.n - 1) / stride + 1;
    if (a.n > max_points) a.n = max_points;
    return a;
  };
  g.x = thin(grid.x);
  g.y = thin(grid.y);
  return g;
}

}  // namespace relsafe::verify
