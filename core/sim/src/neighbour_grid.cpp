#include "relsafe/sim/neighbour_grid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace relsafe {
namespace {

constexpr double kMaxCell = 0x1p30;  // cell indices are clamped here (header)

std::uint64_t cell_hash(std::int64_t cx, std::int64_t cy) {
  std::uint64_t z = static_cast<std::uint64_t>(cx) * 0x9e3779b97f4a7c15ULL ^ static_cast<std::uint64_t>(cy);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;  // splitmix64 finalizer
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

int NeighbourGrid::find_cell(std::int64_t cx, std::int64_t cy) const {
  const std::size_t mask = table_.size() - 1;
  for (std::size_t h = cell_hash(cx, cy) & mask;; h = (h + 1) & mask) {
    const Slot& s = table_[h];
    if (s.cell < 0) return -1;
    if (s.cx == cx && s.cy == cy) return s.cell;
  }
}

void NeighbourGrid::bin(std::span<const Vec2> positions, double range) {
  const std::size_t n = positions.size();
  positions_ = positions;
  range_ = range;
  cell_start_.clear();
  if (n == 0) return;
  // Cells of side c = r(1 + 2⁻²⁰) from the lower-left corner of the swarm.
  Vec2 corner = positions[0];
  for (const Vec2& p : positions) corner = corner.cwiseMin(p);
  const double inv_cell = 1.0 / (range * (1.0 + 0x1p-20));
  cx_.resize(n);
  cy_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cx_[i] = static_cast<std::int64_t>(std::min(std::floor((positions[i].x() - corner.x()) * inv_cell), kMaxCell));
    cy_[i] = static_cast<std::int64_t>(std::min(std::floor((positions[i].y() - corner.y()) * inv_cell), kMaxCell));
  }
  // Occupied cells: hash table (load ≤ 1/2), cell ids in order of first occupant; counting sort by cell.
  table_.assign(std::bit_ceil(2 * n), Slot{});
  const std::size_t mask = table_.size() - 1;
  cell_of_.resize(n);
  int cells = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t h = cell_hash(cx_[i], cy_[i]) & mask;
    while (table_[h].cell >= 0 && !(table_[h].cx == cx_[i] && table_[h].cy == cy_[i])) h = (h + 1) & mask;
    if (table_[h].cell < 0) {
      table_[h] = Slot{cx_[i], cy_[i], cells++};
      cell_start_.push_back(0);
    }
    cell_of_[i] = table_[h].cell;
    ++cell_start_[static_cast<std::size_t>(table_[h].cell)];
  }
  cell_start_.push_back(0);
  int sum = 0;  // exclusive prefix sums, then fill (stable: robots ascending within a cell)
  for (int& c : cell_start_) {
    const int count = c;
    c = sum;
    sum += count;
  }
  order_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    order_[static_cast<std::size_t>(cell_start_[static_cast<std::size_t>(cell_of_[i])]++)] = static_cast<int>(i);
  for (int k = cells; k > 0; --k)
    cell_start_[static_cast<std::size_t>(k)] = cell_start_[static_cast<std::size_t>(k - 1)];
  cell_start_[0] = 0;
}

std::size_t NeighbourGrid::append_neighbours(int robot, std::vector<int>& out) const {
  // Robot i against the robots of the 3 × 3 cells around its own.
  const auto i = static_cast<std::size_t>(robot);
  const double r2 = range_ * range_;
  const std::size_t first = out.size();
  std::size_t candidates = 0;
  for (std::int64_t dx = -1; dx <= 1; ++dx)
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      const int cell = find_cell(cx_[i] + dx, cy_[i] + dy);
      if (cell < 0) continue;
      const auto b = static_cast<std::size_t>(cell_start_[static_cast<std::size_t>(cell)]);
      const auto e = static_cast<std::size_t>(cell_start_[static_cast<std::size_t>(cell) + 1]);
      candidates += e - b;
      for (std::size_t k = b; k < e; ++k) {
        const int j = order_[k];
        if (static_cast<std::size_t>(j) != i &&
            (positions_[static_cast<std::size_t>(j)] - positions_[i]).squaredNorm() <= r2)
          out.push_back(j);
      }
    }
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
  return candidates;
}

std::size_t NeighbourGrid::neighbours_of(int i, std::vector<int>& out) const {
  out.clear();
  return append_neighbours(i, out);
}

void NeighbourGrid::build(std::span<const Vec2> positions, double range) {
  const std::size_t n = positions.size();
  offsets_.assign(n + 1, 0);
  neighbours_.clear();
  candidates_ = 0;
  bin(positions, range);
  for (std::size_t i = 0; i < n; ++i) {
    candidates_ += append_neighbours(static_cast<int>(i), neighbours_);
    offsets_[i + 1] = static_cast<int>(neighbours_.size());
  }
}

}  // namespace relsafe
