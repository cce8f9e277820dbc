// Exact two-variable QP over the box and k half-planes (safety_qp.hpp, solve_box_halfplanes_qp):
// Seidel's incremental algorithm for the QP, and the same one dimension up for the least-violation
// fallback.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "relsafe/core/safety_qp.hpp"

namespace relsafe {
namespace {

using V2 = Eigen::Vector2d;
using Row = HalfPlane<double>;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Rounding allowance of one evaluated constraint aᵀv − b, relative to the size of its terms.
constexpr double kRound = 64.0 * kEps;
constexpr int kMax = kMaxQpHalfPlanes;

// ---- the processing orders: for each k ≤ kMax a fixed pseudo-random permutation of 0..k−1 -------------

constexpr std::size_t order_offset(int k) { return static_cast<std::size_t>(k) * static_cast<std::size_t>(k - 1) / 2; }

struct ProcessingOrders {
  std::array<std::uint8_t, order_offset(kMax + 1)> index{};
  constexpr ProcessingOrders() {
    std::uint64_t state = 0x5eed0f5e1de1ULL;
    for (int k = 1; k <= kMax; ++k) {
      const std::size_t o = order_offset(k);
      for (int i = 0; i < k; ++i) index[o + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
      for (int i = k - 1; i > 0; --i) {  // Fisher–Yates with splitmix64 draws
        state += 0x9e3779b97f4a7c15ULL;
        std::uint64_t z = state;
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        z ^= z >> 31;
        const auto j = static_cast<std::size_t>(z % static_cast<std::uint64_t>(i + 1));
        const std::uint8_t tmp = index[o + static_cast<std::size_t>(i)];
        index[o + static_cast<std::size_t>(i)] = index[o + j];
        index[o + j] = tmp;
      }
    }
  }
};
constexpr ProcessingOrders kOrders{};

// ---- the 1-D step ---------------------------------------------------------------------------------------

/// aᵀv − b exceeds its rounding allowance at v.
inline bool violates(const V2& a, double b, const V2& v) {
  const double ax = a.x() * v.x(), ay = a.y() * v.y();
  const double g = ax + ay - b;
  return g > 0.0 && g > kRound * (std::abs(b) + std::abs(ax) + std::abs(ay));
}

/// The τ-interval of the points p0 + τd (d a unit vector) that satisfy the constraints cut into it.
/// Each bound keeps the rounding allowance of the constraint that set it, translated into τ, so that
/// a segment that is a single point (a polygon's vertex) is not found empty by rounding.
struct Interval {
  double lo = -kInf, hi = kInf;
  double tol_lo = 0.0, tol_hi = 0.0;
  bool empty = false;
  /// den·τ ≤ rhs, with `tol` the allowance of rhs and `den_scale` the size of den's terms.
  void cut(double den, double rhs, double tol, double den_scale) {
    if (std::abs(den) <= kRound * den_scale) {  // parallel to the line: all or nothing
      if (rhs < -tol) empty = true;
      return;
    }
    const double t = rhs / den, dt = tol / std::abs(den);
    if (den > 0.0) {
      if (t < hi) {
        hi = t;
        tol_hi = dt;
      }
    } else if (t > lo) {
      lo = t;
      tol_lo = dt;
    }
  }
  bool is_empty() const { return empty || lo > hi + (tol_lo + tol_hi); }
};

inline void cut_halfplane(Interval& I, const Row& h, const V2& p0, const V2& d) {
  const double ax = h.a.x() * p0.x(), ay = h.a.y() * p0.y();
  I.cut(h.a.x() * d.x() + h.a.y() * d.y(), h.b - (ax + ay), kRound * (std::abs(h.b) + std::abs(ax) + std::abs(ay)),
        std::abs(h.a.x()) + std::abs(h.a.y()));
}

inline void cut_box(Interval& I, const V2& p0, const V2& d, const V2& lo, const V2& hi) {
  for (int c = 0; c < 2; ++c) {
    I.cut(d(c), hi(c) - p0(c), kRound * (std::abs(hi(c)) + std::abs(p0(c))), 1.0);
    I.cut(-d(c), p0(c) - lo(c), kRound * (std::abs(lo(c)) + std::abs(p0(c))), 1.0);
  }
}

/// The lexicographic minimum of (gᵀv, ‖v − v_ref‖²) over the box and rows(0), …, rows(m − 1), by the
/// incremental algorithm of the header; kLinear = false is the QP (g ignored, taken as 0), which stops at
/// the first empty segment. Returns false when a segment was empty (the polygon is empty); v is finite
/// either way.
template <bool kLinear, class Rows>
bool lexicographic_min(const V2& v_ref, const V2& g, const Rows& rows, int m, const V2& lo, const V2& hi, V2& v) {
  // The optimum over the box alone: per coordinate the bound g points away from, or the clipped v_ref.
  if constexpr (kLinear) {
    for (int c = 0; c < 2; ++c) v(c) = g(c) > 0.0 ? lo(c) : (g(c) < 0.0 ? hi(c) : std::clamp(v_ref(c), lo(c), hi(c)));
  } else {
    v = v_ref.cwiseMax(lo).cwiseMin(hi);
  }
  bool nonempty = true;
  for (int j = 0; j < m; ++j) {
    const Row& hj = rows(j);  // a reference where rows(j) returns one, the temporary otherwise
    if (!violates(hj.a, hj.b, v)) continue;
    const double nn = hj.a.squaredNorm();
    if (nn == 0.0) {  // a zero row with b < 0: nothing satisfies it
      if constexpr (!kLinear) return false;
      nonempty = false;
      continue;
    }
    const double inv = 1.0 / std::sqrt(nn);
    const V2 d(-hj.a.y() * inv, hj.a.x() * inv);
    const V2 p0 = v - ((hj.a.dot(v) - hj.b) / nn) * hj.a;  // the current optimum projected onto line j
    Interval I;
    cut_box(I, p0, d, lo, hi);
    for (int l = 0; l < j; ++l) cut_halfplane(I, rows(l), p0, d);
    if (I.is_empty()) {
      if constexpr (!kLinear) return false;
      nonempty = false;
    }
    double tau;
    if (I.lo > I.hi) {
      tau = 0.5 * (I.lo + I.hi);  // a single point up to rounding (or, when empty, the least bad one)
    } else if constexpr (kLinear) {
      const double gd = g.dot(d);
      if (std::abs(gd) <= kRound * (std::abs(g.x()) + std::abs(g.y()))) tau = std::clamp(d.dot(v_ref - p0), I.lo, I.hi);
      else tau = gd > 0.0 ? I.lo : I.hi;
    } else {
      tau = std::clamp(d.dot(v_ref - p0), I.lo, I.hi);
    }
    v = p0 + tau * d;
  }
  return nonempty;
}

/// The fallback of the header over the normalized non-zero rows (K ≥ 1, in processing order): the
/// lexicographic minimum of (max_i (n_iᵀv − c_i), ‖v − v_ref‖²) over the box. Returns the largest
/// normalized violation at the returned v.
double least_violation_point(const V2& v_ref, const Row* rows, int K, const V2& lo, const V2& hi, V2& v) {
  const auto none = [](int) { return Row{V2::Zero(), 0.0}; };
  lexicographic_min<true>(v_ref, rows[0].a, none, 0, lo, hi, v);  // box and row 0: minimize n_0ᵀv
  double t = rows[0].a.dot(v) - rows[0].b;
  for (int i = 1; i < K; ++i) {
    const Row& r = rows[i];
    const double ax = r.a.x() * v.x(), ay = r.a.y() * v.y();
    const double gi = ax + ay - r.b;
    if (gi <= t + kRound * (std::abs(r.b) + std::abs(ax) + std::abs(ay) + std::abs(t))) continue;
    // The optimum moves onto row i's plane t = n_iᵀv − c_i, where row q < i reads (n_q − n_i)ᵀv ≤ c_q − c_i.
    const auto on_plane_of_i = [&](int q) { return Row{rows[q].a - r.a, rows[q].b - r.b}; };
    lexicographic_min<true>(v_ref, r.a, on_plane_of_i, i, lo, hi, v);
    t = r.a.dot(v) - r.b;
  }
  t = -kInf;
  for (int i = 0; i < K; ++i) t = std::max(t, rows[i].a.dot(v) - rows[i].b);
  return t;
}

double max_violation(std::span<const Row> planes, const V2& v) {
  double g = planes.empty() ? 0.0 : -kInf;
  for (const Row& h : planes) g = std::max(g, h.a.dot(v) - h.b);
  return g;
}

std::uint64_t active_mask(std::span<const Row> planes, const V2& v) {
  std::uint64_t mask = 0;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const Row& h = planes[i];
    const double ax = h.a.x() * v.x(), ay = h.a.y() * v.y();
    const double tol =
        kRound * (std::abs(h.b) + std::abs(ax) + std::abs(ay)) + 1e-12 * (std::abs(h.a.x()) + std::abs(h.a.y()));
    if (std::abs(ax + ay - h.b) <= tol) mask |= std::uint64_t{1} << i;
  }
  return mask;
}

}  // namespace

std::string_view qp_status_name(QpStatus s) {
  switch (s) {
    case QpStatus::optimal: return "optimal";
    case QpStatus::infeasible: return "infeasible";
    case QpStatus::over_capacity: return "over_capacity";
  }
  return "unknown";
}

MultiQpResult solve_box_halfplanes_qp(const Eigen::Vector2d& v_ref, std::span<const HalfPlane<double>> planes,
                                      const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  RELSAFE_ASSERT((lo.array() <= hi.array()).all());  // a box (NaN bounds fail too)
  MultiQpResult r;
  r.v = v_ref.cwiseMax(lo).cwiseMin(hi);
  const int k = static_cast<int>(planes.size());
  if (k > kMax) {
    r.status = QpStatus::over_capacity;
    r.violation = max_violation(planes, r.v);
    return r;
  }
  if (k == 0) return r;

  // The non-zero rows in processing order; a zero row is a constant (header).
  const std::uint8_t* order = kOrders.index.data() + order_offset(k);
  std::array<Row, kMax> rows;
  int m = 0;
  bool zero_row_fails = false;
  for (int j = 0; j < k; ++j) {
    const Row& h = planes[order[j]];
    if (h.a.x() == 0.0 && h.a.y() == 0.0) {
      zero_row_fails = zero_row_fails || h.b < 0.0;
      continue;
    }
    rows[static_cast<std::size_t>(m++)] = h;
  }
  const auto row = [&rows](int j) -> const Row& { return rows[static_cast<std::size_t>(j)]; };
  V2 v;
  bool feasible = lexicographic_min<false>(v_ref, V2::Zero(), row, m, lo, hi, v);
  if (!feasible) {
    for (int j = 0; j < m; ++j) {
      Row& h = rows[static_cast<std::size_t>(j)];
      const double s = 1.0 / h.a.norm();
      h = {h.a * s, h.b * s};
    }
    const double t = least_violation_point(v_ref, rows.data(), m, lo, hi, v);
    if (t > 0.0) {
      r.least_violation = t;
    } else {
      feasible = true;  // rounding put the least-violating point inside: the polygon is a sliver
    }
  }
  r.v = v.cwiseMax(lo).cwiseMin(hi);  // the box holds exactly
  r.violation = max_violation(planes, r.v);
  r.status = feasible && !zero_row_fails ? QpStatus::optimal : QpStatus::infeasible;
  r.active_mask = active_mask(planes, r.v);
  return r;
}

}  // namespace relsafe
