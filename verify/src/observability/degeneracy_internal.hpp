#pragma once
// Internal: the exact tag-geometry predicates (CGAL, Epick kernel), inline for the map kernel.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include "relsafe/verify/degeneracy.hpp"

namespace relsafe::verify::detail {

using ExactKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using ExactPoint = ExactKernel::Point_2;

inline ExactPoint exact_point(const Vec2& v) { return ExactPoint(v.x(), v.y()); }

/// Exact: are a, b, c on one line (true when two of them coincide)?
inline bool collinear_exact(const ExactPoint& a, const ExactPoint& b, const ExactPoint& c) {
  return CGAL::orientation(a, b, c) == CGAL::COLLINEAR;
}

/// Calls f(i, j, k) for every triple of tag indices that mixes both robots (i < j < k).
template <class F>
void for_each_mixed_triple(int n_self, int n_total, F&& f) {
  for (int i = 0; i < n_total; ++i)
    for (int j = i + 1; j < n_total; ++j)
      for (int k = j + 1; k < n_total; ++k) {
        const bool any_self = i < n_self;    // i is the smallest index
        const bool any_other = k >= n_self;  // k is the largest
        if (any_self && any_other) f(i, j, k);
      }
}

/// Flags (and, when `report` is given, the details) of tag points; exact decisions only.
inline std::uint8_t classify(const TagPoints& t, DegeneracyReport* report) {
  const int n = t.size();
  ExactPoint P[2 * kMaxTags];
  for (int i = 0; i < n; ++i) P[i] = exact_point(t.pt[static_cast<std::size_t>(i)]);
  std::uint8_t flags = kNoDegeneracy;

  // Coincident own/other pairs (exact equality of the doubles). Only the n × n corner is written and
  // read (no clearing of the whole kMaxTags-sized table).
  bool same[2 * kMaxTags][2 * kMaxTags];
  for (int i = 0; i < n; ++i) {
    same[i][i] = true;
    for (int j = i + 1; j < n; ++j) same[i][j] = same[j][i] = (P[i] == P[j]);
  }
  for (int a = 0; a < t.n_self; ++a)
    for (int b = t.n_self; b < n; ++b)
      if (same[a][b]) {
        flags |= kCoincident;
        if (report) report->coincident_pairs.push_back({a + 1, b + 1});
      }

  // All collinear: pick two distinct points a, b; every other point on line ab.
  int ia = 0, ib = -1;
  for (int j = 1; j < n && ib < 0; ++j)
    if (!same[ia][j]) ib = j;
  bool all = true;
  if (ib >= 0)
    for (int k = 0; k < n && all; ++k)
      if (k != ia && k != ib) all = collinear_exact(P[ia], P[ib], P[k]);
  if (all && n >= 3) flags |= kAllCollinear;

  // Three collinear (mixed triples of distinct points), only when not all are.
  if (!(flags & kAllCollinear)) {
    for_each_mixed_triple(t.n_self, n, [&](int i, int j, int k) {
      if (same[i][j] || same[i][k] || same[j][k]) return;
      if (report == nullptr && (flags & kThreeCollinear)) return;
      if (collinear_exact(P[i], P[j], P[k])) {
        flags |= kThreeCollinear;
        if (report) report->collinear_triples.push_back({i + 1, j + 1, k + 1});
      }
    });
  }
  if (report) report->flags = flags;
  return flags;
}

/// The map kernel's version of classify(): the same exact decisions, with what depends on the layout
/// only (own tags as exact points, which own pairs are distinct and collinear) set up once per slice,
/// and every orientation test evaluated once per pose. Valid when the own tags are pairwise distinct
/// (as layout files and parameter sets require); otherwise `general` is set and classify() is used.
class PoseClassifier {
 public:
  explicit PoseClassifier(const TagLayout& rotated)
      : n_self_(static_cast<int>(rotated.self.cols())), n_other_(static_cast<int>(rotated.other.cols())) {
    for (int a = 0; a < n_self_; ++a) own_[a] = exact_point(rotated.self.col(a));
    for (int a = 0; a < n_self_; ++a)
      for (int b = a + 1; b < n_self_; ++b) general_ = general_ || own_[a] == own_[b];
    own_collinear_ = true;
    for (int k = 2; k < n_self_ && !general_; ++k)
      own_collinear_ = own_collinear_ && collinear_exact(own_[0], own_[1], own_[k]);
    general_ = general_ || n_self_ < 2 || n_self_ + n_other_ < 3;
  }
  bool general() const { return general_; }

  /// Flags of the pose whose other-robot tags are `q` (n_other points in frame 1).
  std::uint8_t flags(const Vec2* q) const {
    ExactPoint Q[kMaxTags];
    for (int m = 0; m < n_other_; ++m) Q[m] = exact_point(q[m]);
    std::uint8_t f = kNoDegeneracy;
    bool coinc[kMaxTags][kMaxTags];  // own n, other m
    for (int n = 0; n < n_self_; ++n)
      for (int m = 0; m < n_other_; ++m) {
        coinc[n][m] = own_[n] == Q[m];
        if (coinc[n][m]) f |= kCoincident;
      }
    // Orientation of (r_a, r_b, q_m) for own pairs: all collinear iff the own tags are and every q_m
    // is on the line r_0 r_1 (r_0 ≠ r_1).
    bool col01[kMaxTags];
    bool all = own_collinear_;
    for (int m = 0; m < n_other_; ++m) {
      col01[m] = collinear_exact(own_[0], own_[1], Q[m]);
      all = all && col01[m];
    }
    if (all) return static_cast<std::uint8_t>(f | kAllCollinear);
    // Three collinear: triples of distinct points mixing both robots.
    for (int a = 0; a < n_self_; ++a)
      for (int b = a + 1; b < n_self_; ++b)
        for (int m = 0; m < n_other_; ++m) {
          if (coinc[a][m] || coinc[b][m]) continue;
          if (a == 0 && b == 1 ? col01[m] : collinear_exact(own_[a], own_[b], Q[m]))
            return static_cast<std::uint8_t>(f | kThreeCollinear);
        }
    for (int n = 0; n < n_self_; ++n)
      for (int m = 0; m < n_other_; ++m)
        for (int l = m + 1; l < n_other_; ++l) {
          if (coinc[n][m] || coinc[n][l] || Q[m] == Q[l]) continue;
          if (collinear_exact(own_[n], Q[m], Q[l])) return static_cast<std::uint8_t>(f | kThreeCollinear);
        }
    return f;
  }

 private:
  int n_self_, n_other_;
  ExactPoint own_[kMaxTags];
  bool own_collinear_ = true;
  bool general_ = false;
};

}  // namespace relsafe::verify::detail
