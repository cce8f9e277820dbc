#pragma once
/// @file neighbour_grid.hpp
/// Which robots are within a range of each other (docs/swarm.md), without comparing every pair: the
/// robots are binned into square cells of side c slightly larger than the range r, so that two robots
/// within r lie in the same or adjacent cells, and each robot is compared only with the robots of the
/// 3 × 3 cells around its own. Occupied cells are found through a hash table, so empty space costs
/// nothing.
///
/// Contract (tests/sim/neighbour_grid_test.cpp, against the O(N²) scan):
///  - neighbours(i) = { j ≠ i : ‖p_j − p_i‖² ≤ r² } (evaluated as (p_j − p_i).squaredNorm() ≤ r * r),
///    sorted by increasing index; j ∈ neighbours(i) ⇔ i ∈ neighbours(j).
///  - c = r (1 + 2⁻²⁰): a pair at exactly r (or a rounding above) is never split by the binning for
///    positions within 2³⁰ cells of the swarm's lower-left corner (cell indices beyond that are clamped,
///    which only adds candidates).
///  - cost O(N + C), C the pairs of robots in adjacent cells, which is O(pairs within r) when the number of
///    robots per cell is bounded (it is for robots that do not overlap: at most (c/2R + 1)² per cell).
///  - build() reuses its storage: no allocation once it has seen the swarm's size and pair count.
///  - deterministic: the result depends on the positions and r only.
#include <cstdint>
#include <span>
#include <vector>

#include "relsafe/core/se2.hpp"

namespace relsafe {

class NeighbourGrid {
 public:
  /// Indexes `positions` (one robot each, finite, in one world frame) for the pairs within `range` > 0:
  /// bin(), then every robot's neighbours_of().
  void build(std::span<const Vec2> positions, double range);

  /// Bins `positions` into the cells only (O(N)), for neighbours_of(); `positions` must stay valid and
  /// unchanged until the queries are done. neighbours() and pair_count() are those of the last build().
  void bin(std::span<const Vec2> positions, double range);
  /// The robots within range of robot i of the last bin() or build(), in increasing index order, into `out`
  /// (cleared first; no allocation once it has the capacity); returns the candidates compared. Reads the
  /// grid only, so threads may query different robots at once.
  std::size_t neighbours_of(int i, std::vector<int>& out) const;

  /// The robots within range of robot i, in increasing index order.
  std::span<const int> neighbours(int i) const {
    const auto b = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(i)]);
    const auto e = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(i) + 1]);
    return std::span<const int>(neighbours_).subspan(b, e - b);
  }
  int robot_count() const { return static_cast<int>(offsets_.size()) - 1; }
  /// Unordered pairs within range.
  std::size_t pair_count() const { return neighbours_.size() / 2; }
  /// Candidate comparisons of the last build() (pairs in adjacent cells, each counted from both sides).
  std::size_t candidate_count() const { return candidates_; }

 private:
  struct Slot {
    std::int64_t cx = 0, cy = 0;
    int cell = -1;  ///< −1: empty
  };
  int find_cell(std::int64_t cx, std::int64_t cy) const;
  std::size_t append_neighbours(int robot, std::vector<int>& out) const;

  std::span<const Vec2> positions_;  ///< of the last bin()
  double range_ = 0.0;

  std::vector<Slot> table_;            ///< open addressing, size a power of two ≥ 2N
  std::vector<std::int64_t> cx_, cy_;  ///< each robot's cell coordinates
  std::vector<int> cell_of_;           ///< each robot's cell
  std::vector<int> cell_start_;        ///< robots of cell k: order_[cell_start_[k] .. cell_start_[k + 1])
  std::vector<int> order_;             ///< robots sorted by cell, increasing index within a cell
  std::vector<int> offsets_{0};        ///< neighbours of i: neighbours_[offsets_[i] .. offsets_[i + 1])
  std::vector<int> neighbours_;
  std::size_t candidates_ = 0;
};

}  // namespace relsafe
