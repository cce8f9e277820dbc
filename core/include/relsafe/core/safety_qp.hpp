#pragma once
/// @file safety_qp.hpp
/// Exact solution of the safety QP   min ‖v − v_ref‖²  s.t.  aᵀv ≤ b,  lo ≤ v ≤ hi   in N variables
/// (N = 2 for one robot's filter, N = 4 for the centralized reference of Theorem 4).
///
/// Method. λ ≥ 0 is the multiplier of the half-plane. The optimum is clip(v_ref) when that point satisfies
/// aᵀv ≤ b; the QP is infeasible when the box misses the half-plane (φ < 0, halfplane_feasibility_margin).
/// Otherwise the constraint is active at the optimum, which is then
///  - N = 2: the point of the segment {aᵀv = b} ∩ box nearest v_ref, in closed form (detail::solve_active_2d):
///    a few dozen flops;
///  - N > 2: v(λ) = clip(v_ref − λa) at the root of g(λ) = aᵀv(λ) − b, which is continuous, piecewise linear
///    and non-increasing, with breakpoints where a coordinate enters or leaves its bound; the root is found
///    exactly on the piece where g changes sign: O(N log N) flops.
///
/// Contract (checked by tests/core/safety_qp_test.cpp against a general NLP solver):
///  - feasible ⇔ the box meets the half-plane; then v is the unique minimizer, lo ≤ v ≤ hi and
///    aᵀv ≤ b up to rounding, and (v, λ) satisfy the KKT conditions;
///  - infeasible ⇒ v is the admissible input that violates the constraint least (minimizes aᵀv over
///    the box), closest to v_ref among those; `violation` = aᵀv − b > 0. Never a NaN.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <utility>

#include "relsafe/core/conditions.hpp"
#include "relsafe/core/contracts.hpp"

namespace relsafe {

template <int N>
struct QpResult {
  Eigen::Matrix<double, N, 1> v;
  double lambda = 0.0;     ///< multiplier of the half-plane (0 when inactive or infeasible)
  double violation = 0.0;  ///< aᵀv − b at the returned v (≤ 0 up to rounding when feasible)
  bool feasible = true;
  bool constraint_active = false;
};

namespace detail {
/// c ? x : y without a branch (the operands are both evaluated).
inline double select(bool c, double x, double y) {
  const std::uint64_t m = std::uint64_t{0} - static_cast<std::uint64_t>(c);
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(x) & m) | (std::bit_cast<std::uint64_t>(y) & ~m));
}
/// t when t > 0, else +∞ (also for NaN).
inline double positive_or_inf(double t) { return select(t > 0.0, t, std::numeric_limits<double>::infinity()); }
/// Ascending order (insertion sort: 2N ≤ 8 entries).
template <std::size_t M>
void sort_breakpoints(std::array<double, M>& t) {
  for (std::size_t i = 1; i < M; ++i)
    for (std::size_t j = i; j > 0 && t[j - 1] > t[j]; --j) std::swap(t[j - 1], t[j]);
}

/// The two-variable QP when its constraint is active: clip(v_ref) violates aᵀv ≤ b (so a ≠ 0) and the box
/// meets the half-plane (φ ≥ 0).
///
/// Why the optimum v* lies on the line L = {aᵀv = b}: if aᵀv* < b, the half-plane is inactive at v*, so v* is a
/// local, hence (convexity) the global, minimizer of ‖v − v_ref‖² over the box alone, which is clip(v_ref) —
/// infeasible, a contradiction. So v* minimizes ‖v − v_ref‖² over the segment S = L ∩ box (non-empty since
/// φ ≥ 0). Parametrize L by v = w + t d with w = v_ref − λ₀a, λ₀ = (aᵀv_ref − b)/‖a‖², the projection of
/// v_ref onto L, and d = (−a₁, a₀) ⊥ a: ‖w + t d − v_ref‖² = ‖λ₀a‖² + t²‖d‖², so v* = w + t* d with t* the
/// point of S's interval [t_lo, t_hi] nearest 0 (a convex function of one variable over an interval).
/// Multipliers: v_ref − v* = λa + μ with box multipliers μ (μ_i ≤ 0 at lo_i, ≥ 0 at hi_i, 0 in between).
/// When t* = 0, μ = 0 and λ = λ₀. Otherwise v* is an end of S, where a coordinate k sits at a bound and the
/// other, j, has a_j = ±d_k ≠ 0; a coordinate i at lo_i (hi_i) admits every λ with v_ref,i − λa_i ≤ lo_i
/// (≥ hi_i), a half-line ending at λ_i = (v_ref,i − v*_i)/a_i, and a free one only λ = λ_i. The set of
/// valid λ ≥ 0 is not empty (KKT holds at the optimum of a convex QP with linear constraints), and its
/// least element is the largest of 0 and the λ_i that bound it from below: that is the λ returned.
inline void solve_active_2d(const Eigen::Vector2d& v_ref, const Eigen::Vector2d& a, double b, const Eigen::Vector2d& lo,
                            const Eigen::Vector2d& hi, QpResult<2>& r) {
  const auto in_box = [&](const Eigen::Vector2d& v) {
    return (v(0) >= lo(0)) & (v(0) <= hi(0)) & (v(1) >= lo(1)) & (v(1) <= hi(1));
  };
  const double lam0 = (a(0) * v_ref(0) + a(1) * v_ref(1) - b) / (a(0) * a(0) + a(1) * a(1));
  const Eigen::Vector2d w = v_ref - lam0 * a;
  if (in_box(w)) {  // t* = 0, most active calls
    r.v = w;
    r.lambda = std::max(lam0, 0.0);
    return;
  }
  constexpr double inf = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d d(-a(1), a(0));
  double t_enter[2], t_leave[2];  // coordinate i is in [lo_i, hi_i] for t in [t_enter[i], t_leave[i]]
  for (int i = 0; i < 2; ++i) {
    const double p = (lo(i) - w(i)) / d(i), q = (hi(i) - w(i)) / d(i);
    t_enter[i] = select(d(i) != 0.0, std::min(p, q), -inf);
    t_leave[i] = select(d(i) != 0.0, std::max(p, q), inf);
  }
  const double t_lo = std::max(t_enter[0], t_enter[1]), t_hi = std::min(t_leave[0], t_leave[1]);
  if (!(t_lo > 0.0) && !(t_hi < 0.0)) {  // w is in the box up to rounding
    r.v = w.cwiseMax(lo).cwiseMin(hi);
    r.lambda = std::max(lam0, 0.0);
    return;
  }
  // The end of S nearest t = 0: coordinate k reaches its bound there; the other coordinate follows from L.
  const bool near_end_is_lo = t_lo > 0.0;
  const int k = near_end_is_lo ? (t_enter[0] >= t_enter[1] ? 0 : 1) : (t_leave[0] <= t_leave[1] ? 0 : 1);
  const int j = 1 - k;
  const bool at_lo = near_end_is_lo == (d(k) > 0.0);
  r.v(k) = at_lo ? lo(k) : hi(k);
  r.v(j) = std::clamp((b - a(k) * r.v(k)) / a(j), lo(j), hi(j));
  double lam = 0.0;
  for (int i = 0; i < 2; ++i) {
    if (a(i) == 0.0) continue;
    const bool on_lo = r.v(i) == lo(i), on_hi = r.v(i) == hi(i);
    const bool bounds_below = (on_lo == on_hi) ? !on_lo : (on_lo == (a(i) > 0.0));  // free, or the sign rule
    if (bounds_below) lam = std::max(lam, (v_ref(i) - r.v(i)) / a(i));
  }
  r.lambda = lam;
}
}  // namespace detail

template <int N>
QpResult<N> solve_box_halfplane_qp(const Eigen::Matrix<double, N, 1>& v_ref, const Eigen::Matrix<double, N, 1>& a,
                                   double b, const Eigen::Matrix<double, N, 1>& lo,
                                   const Eigen::Matrix<double, N, 1>& hi) {
  using VecN = Eigen::Matrix<double, N, 1>;
  RELSAFE_ASSERT((lo.array() <= hi.array()).all());  // a box (NaN bounds fail too)
  QpResult<N> r;
  const VecN v0 = v_ref.cwiseMax(lo).cwiseMin(hi);
  const double g0 = a.dot(v0) - b;
  if (g0 <= 0.0) {
    r.v = v0;
    r.violation = g0;
    return r;
  }
  // Least value of aᵀv over the box; coordinates with a_i = 0 stay at the clipped reference.
  VecN v_min;
  for (int i = 0; i < N; ++i) v_min(i) = detail::select(a(i) > 0.0, lo(i), detail::select(a(i) < 0.0, hi(i), v0(i)));
  const double g_min = a.dot(v_min) - b;
  if (g_min > 0.0) {
    r.v = v_min;
    r.violation = g_min;
    r.feasible = false;
    return r;
  }
  r.constraint_active = true;
  if constexpr (N == 2) {
    // The closed form divides by ‖a‖²; below the smallest normal double (|a| < 1e-154) that square loses its
    // digits or underflows to 0, and the walk below, which divides by the a_i themselves, answers instead.
    if (a(0) * a(0) + a(1) * a(1) >= std::numeric_limits<double>::min()) {
      detail::solve_active_2d(v_ref, a, b, lo, hi, r);
      r.violation = a.dot(r.v) - b;
      return r;
    }
  }
  // Breakpoints of λ ↦ clip(v_ref − λa): where coordinate i reaches a bound. The non-positive ones are
  // replaced by +∞ (as is a_i = 0, whose quotient is ±∞ or NaN) and sort last: the loops below have no
  // data-dependent branch until the piece walk (a selection, not a branch; this is the hot path).
  std::array<double, 2 * N> breaks;
  for (int i = 0; i < N; ++i) {
    breaks[static_cast<std::size_t>(2 * i)] = detail::positive_or_inf((v_ref(i) - hi(i)) / a(i));
    breaks[static_cast<std::size_t>(2 * i + 1)] = detail::positive_or_inf((v_ref(i) - lo(i)) / a(i));
  }
  detail::sort_breakpoints(breaks);
  int nb = 0;
  for (const double t : breaks) nb += t < std::numeric_limits<double>::infinity() ? 1 : 0;
  auto v_of = [&](double lam) -> VecN { return (v_ref - lam * a).cwiseMax(lo).cwiseMin(hi); };
  double lam_prev = 0.0, g_prev = g0;
  for (int j = 0; j <= nb; ++j) {
    const bool last = (j == nb);
    const double lam_next = last ? lam_prev : breaks[static_cast<std::size_t>(j)];
    const double g_next = last ? g_min : a.dot(v_of(lam_next)) - b;
    if (last || g_next <= 0.0) {
      // On (lam_prev, lam_next) the free coordinates move with slope −a_i: g is linear there.
      const double lam_mid = last ? lam_prev + 1.0 : 0.5 * (lam_prev + lam_next);
      const VecN v_mid = v_ref - lam_mid * a;
      double slope = 0.0;  // −dg/dλ = Σ_{free i} a_i²
      for (int i = 0; i < N; ++i) slope += detail::select(v_mid(i) > lo(i) && v_mid(i) < hi(i), a(i) * a(i), 0.0);
      double lam = detail::select(slope > 0.0, lam_prev + g_prev / slope, lam_prev);
      if (!last) lam = std::min(std::max(lam, lam_prev), lam_next);  // clamp to the piece
      r.lambda = lam;
      r.v = v_of(lam);
      r.violation = a.dot(r.v) - b;
      return r;
    }
    lam_prev = lam_next;
    g_prev = g_next;
  }
  // Unreachable: g(∞) = g_min ≤ 0 guarantees a crossing above.
  r.v = v_min;
  r.violation = g_min;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Any number of half-planes and the box, two variables (one robot's filter over its neighbours, and
// over the hypotheses of a multi-hypothesis estimate: safety_filter.hpp).

/// Most half-planes solve_box_halfplanes_qp accepts. A robot of a hexagonal lattice whose activation
/// range covers the first three rings has 36 neighbours; a crowded swarm stays well below this.
inline constexpr int kMaxQpHalfPlanes = 64;

enum class QpStatus : std::uint8_t {
  optimal,        ///< the polygon box ∩ half-planes is non-empty; v is its point nearest v_ref
  infeasible,     ///< the polygon is empty; v is the least-violating admissible input (fallback below)
  over_capacity,  ///< more than kMaxQpHalfPlanes half-planes: refused, v = clip(v_ref) (nothing enforced)
};
std::string_view qp_status_name(QpStatus s);

struct MultiQpResult {
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  double violation = 0.0;        ///< max_i (a_iᵀv − b_i) at v (≤ 0 up to rounding when optimal); 0 when k = 0
  double least_violation = 0.0;  ///< t* = min over the box of max_i (a_iᵀv − b_i)/‖a_i‖ when infeasible, else 0
  QpStatus status = QpStatus::optimal;
  std::uint64_t active_mask = 0;  ///< bit i: half-plane i holds with equality (to rounding) at v
  bool feasible() const { return status == QpStatus::optimal; }
};

/// min ‖v − v_ref‖²  s.t.  a_iᵀv ≤ b_i (i < k),  lo ≤ v ≤ hi  (lo ≤ hi), in two variables, solved exactly.
///
/// Method (Seidel's incremental algorithm, as for 2-D linear programs). Let v_j be the optimum over the
/// box and the first j half-planes in the processing order. v_0 = clip(v_ref). If v_{j−1} satisfies
/// half-plane j, v_j = v_{j−1}; otherwise (strict convexity) v_j lies on its line a_jᵀv = b_j, so v_j is
/// the point of the segment {line j} ∩ box ∩ {half-planes < j} nearest v_ref — a 1-D problem over an
/// interval found in O(j). An empty interval proves the polygon empty. The order is a fixed
/// pseudo-random permutation of 0..k−1 (a compile-time table depending on k only, so results are
/// deterministic); for inputs whose order is unrelated to it the expected cost is O(k) (line j is
/// visited with probability ≤ 2/j), the worst case O(k²). No allocation; k ≤ kMaxQpHalfPlanes.
///
/// Contract (tests/core/multi_qp_test.cpp, against NLopt's SLSQP and by brute force):
///  - k = 0: v = clip(v_ref). k = 1: what solve_box_halfplane_qp<2> returns, up to rounding.
///  - a row with a_i = 0 is a constant: vacuous when b_i ≥ 0; when b_i < 0 the QP is infeasible and that
///    row's violation −b_i is the same at every v, so v is chosen by the other rows (their optimum, or
///    their fallback) — never a NaN.
///  - optimal ⇔ the polygon is non-empty (up to rounding); then v is its point nearest v_ref, inside the
///    box exactly and inside every half-plane up to rounding (a small multiple of ε(|b_i| + |a_i|ᵀ|v|);
///    the tests check a_iᵀv − b_i ≤ 10⁻¹²(1 + ‖a_i‖) on instances of size 1).
///  - infeasible ⇒ fallback: v minimizes the largest NORMALIZED violation max_i (a_iᵀv − b_i)/‖a_i‖ over
///    the box (the least uniform outward shift t* of every line that makes the polygon non-empty; a
///    distance in velocity space, unchanged by scaling a row), and among those minimizers v is the one
///    nearest v_ref: the lexicographic minimum of (max_i (n_iᵀv − c_i), ‖v − v_ref‖²) with n_i = a_i/‖a_i‖,
///    c_i = b_i/‖a_i‖. It is the same incremental algorithm one dimension up, in (v, t): a violated row
///    i puts the optimum on its plane t = n_iᵀv − c_i, where the earlier rows become the half-planes
///    (n_j − n_i)ᵀv ≤ c_j − c_i and the objective is n_iᵀv, then ‖v − v_ref‖²: expected O(k), worst
///    O(k³). `least_violation` = t* > 0 and `violation` = max_i (a_iᵀv − b_i) > 0. With one row the
///    fallback minimizes a_1ᵀv over the box, as solve_box_halfplane_qp<2> does.
///  - k > kMaxQpHalfPlanes: status over_capacity, v = clip(v_ref).
MultiQpResult solve_box_halfplanes_qp(const Eigen::Vector2d& v_ref, std::span<const HalfPlane<double>> planes,
                                      const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);

}  // namespace relsafe
