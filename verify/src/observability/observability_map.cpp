// The observability map kernel: per heading slice the other robot's tags are rotated once; per row of
// poses core's Jacobian rows (4.28), the closed-form spectrum (a vectorized loop) and the exact predicates.
#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "degeneracy_internal.hpp"
#include "observability_rows.hpp"
#include "relsafe/verify/observability.hpp"

namespace relsafe::verify {

ObservabilityMap compute_observability_map(const TagLayout& layout, double range_variance, const MapGrid& grid,
                                           const MapOptions& opt) {
  ObservabilityMap m;
  compute_observability_map(layout, range_variance, grid, opt, m);
  return m;
}

void compute_observability_map(const TagLayout& layout, double range_variance, const MapGrid& grid,
                               const MapOptions& opt, ObservabilityMap& m) {
  if (!(range_variance > 0.0)) throw std::invalid_argument("compute_observability_map: range variance must be > 0");
  if (grid.x.n < 1 || grid.y.n < 1 || grid.psi_deg.n < 1)
    throw std::invalid_argument("compute_observability_map: every grid axis needs at least one point");
  m.grid = grid;
  m.layout = layout;
  m.range_variance = range_variance;
  m.rank_tolerance = opt.rank_tolerance;
  const std::size_t N = grid.size();
  m.lambda1.resize(N);
  m.lambda2.resize(N);
  m.lambda3.resize(N);
  m.crlb_position.resize(N);
  m.rank.resize(N);
  m.flags.resize(N);

  const int nx = grid.x.n, ny = grid.y.n, ns = grid.psi_deg.n;
  std::vector<double> xs(static_cast<std::size_t>(nx)), ys(static_cast<std::size_t>(ny));
  for (int i = 0; i < nx; ++i) xs[static_cast<std::size_t>(i)] = grid.x.at(i);
  for (int j = 0; j < ny; ++j) ys[static_cast<std::size_t>(j)] = grid.y.at(j);
  // What depends on ψ only: the other robot's tags R(ψ) r_m (exact at quarter turns).
  std::vector<TagLayout> slice(static_cast<std::size_t>(ns));
  for (int s = 0; s < ns; ++s)
    slice[static_cast<std::size_t>(s)] = rotate_other_tags(layout, rotation_degrees(grid.psi_deg.at(s)));

  const int n_self = static_cast<int>(layout.self.cols()), n_other = static_cast<int>(layout.other.cols());
  const double tol = opt.rank_tolerance;
  const double inv_variance = 1.0 / range_variance;  // as in spectrum_from_invariants(G, variance)
  const int rows = ns * ny;
  std::atomic<int> next{0};
  std::vector<detail::PoseClassifier> classifier;
  for (const TagLayout& L : slice) classifier.emplace_back(L);
  // Each row is done in two passes over its cells: Jacobian, invariants and spectrum (vectorized), then
  // rank and the exact flags (CGAL, per cell).
  auto worker = [&] {
    TagPoints t;
    t.n_self = n_self;
    t.n_other = n_other;
    Vec2 q[kMaxTags];
    for (int row = next.fetch_add(1, std::memory_order_relaxed); row < rows;
         row = next.fetch_add(1, std::memory_order_relaxed)) {
      const int s = row / ny, j = row % ny;
      const TagLayout& L = slice[static_cast<std::size_t>(s)];
      const detail::PoseClassifier& C = classifier[static_cast<std::size_t>(s)];
      for (int n = 0; n < n_self; ++n) t.pt[static_cast<std::size_t>(n)] = L.self.col(n);
      const double y = ys[static_cast<std::size_t>(j)];
      const std::size_t k0 = grid.index(0, j, s);
      detail::row_spectra(
          L, xs.data(), nx, y, range_variance, inv_variance,
          {m.lambda1.data() + k0, m.lambda2.data() + k0, m.lambda3.data() + k0, m.crlb_position.data() + k0});
      for (int i = 0; i < nx; ++i) {
        const std::size_t k = k0 + static_cast<std::size_t>(i);
        InformationSpectrum sp;
        sp.eig = {m.lambda1[k], m.lambda2[k], m.lambda3[k]};
        m.rank[k] = static_cast<std::uint8_t>(sp.rank(tol));
      }
      for (int i = 0; i < nx; ++i) {
        const Vec2 p(xs[static_cast<std::size_t>(i)], y);
        // The other robot's tags in frame 1: the same doubles as the lever arms of the Jacobian.
        for (int o = 0; o < n_other; ++o) q[o] = p + L.other.col(o);
        const std::size_t k = k0 + static_cast<std::size_t>(i);
        if (!C.general()) {
          m.flags[k] = C.flags(q);
        } else {
          for (int o = 0; o < n_other; ++o) t.pt[static_cast<std::size_t>(n_self + o)] = q[o];
          m.flags[k] = detail::classify(t, nullptr);
        }
      }
    }
  };
  int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::clamp(threads, 1, std::max(rows, 1));
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
}

}  // namespace relsafe::verify
