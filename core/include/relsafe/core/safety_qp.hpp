#pragma once
/// @file safety_qp.hpp
/// Exact solution of the safety QP   min ‖v − v_ref‖²  s.t.  aᵀv ≤ b,  lo ≤ v ≤ hi   in N variables
/// (N = 2 for one robot's filter, N = 4 for the centralized reference of Theorem 4).
///
/// Method (an active-set enumeration specialised to one half-plane and a box): the KKT conditions
/// give v(λ) = clip(v_ref − λa, lo, hi) for the multiplier λ ≥ 0 of the half-plane, and
/// g(λ) = aᵀv(λ) − b is continuous, piecewise linear and non-increasing, with breakpoints where a
/// coordinate enters or leaves its bound. The optimum is λ = 0 when v(0) is feasible, otherwise the
/// root of g, found exactly on the piece where it changes sign. The cost is O(N log N) flops.
///
/// Contract (checked by tests/core/safety_qp_test.cpp against a general NLP solver):
///  - feasible ⇔ the box meets the half-plane; then v is the unique minimizer, lo ≤ v ≤ hi and
///    aᵀv ≤ b up to rounding, and (v, λ) satisfy the KKT conditions;
///  - infeasible ⇒ v is the admissible input that violates the constraint least (minimizes aᵀv over
///    the box), closest to v_ref among those; `violation` = aᵀv − b > 0. Never a NaN.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <utility>

namespace relsafe {

template <int N>
struct QpResult {
  Eigen::Matrix<double, N, 1> v;
  double lambda = 0.0;     ///< multiplier of the half-plane (0 when inactive or infeasible)
  double violation = 0.0;  ///< aᵀv − b at the returned v (≤ 0 up to rounding when feasible)
  bool feasible = true;
  bool constraint_active = false;
};

template <int N>
QpResult<N> solve_box_halfplane_qp(const Eigen::Matrix<double, N, 1>& v_ref, const Eigen::Matrix<double, N, 1>& a,
                                   double b, const Eigen::Matrix<double, N, 1>& lo,
                                   const Eigen::Matrix<double, N, 1>& hi) {
  using VecN = Eigen::Matrix<double, N, 1>;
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
  for (int i = 0; i < N; ++i) v_min(i) = a(i) > 0.0 ? lo(i) : (a(i) < 0.0 ? hi(i) : v0(i));
  const double g_min = a.dot(v_min) - b;
  if (g_min > 0.0) {
    r.v = v_min;
    r.violation = g_min;
    r.feasible = false;
    return r;
  }
  r.constraint_active = true;
  // Breakpoints of λ ↦ clip(v_ref − λa): where coordinate i reaches a bound.
  std::array<double, 2 * N> breaks;
  int nb = 0;
  for (int i = 0; i < N; ++i) {
    if (a(i) == 0.0) continue;
    const double t_hi = (v_ref(i) - hi(i)) / a(i);
    const double t_lo = (v_ref(i) - lo(i)) / a(i);
    if (t_hi > 0.0) breaks[nb++] = t_hi;
    if (t_lo > 0.0) breaks[nb++] = t_lo;
  }
  for (int i = 1; i < nb; ++i)  // insertion sort: at most 2N entries
    for (int j = i; j > 0 && breaks[j - 1] > breaks[j]; --j) std::swap(breaks[j - 1], breaks[j]);
  auto v_of = [&](double lam) -> VecN { return (v_ref - lam * a).cwiseMax(lo).cwiseMin(hi); };
  double lam_prev = 0.0, g_prev = g0;
  for (int j = 0; j <= nb; ++j) {
    const bool last = (j == nb);
    const double lam_next = last ? lam_prev : breaks[j];
    const double g_next = last ? g_min : a.dot(v_of(lam_next)) - b;
    if (last || g_next <= 0.0) {
      // On (lam_prev, lam_next) the free coordinates move with slope −a_i: g is linear there.
      const double lam_mid = last ? lam_prev + 1.0 : 0.5 * (lam_prev + lam_next);
      const VecN v_mid = v_ref - lam_mid * a;
      double slope = 0.0;  // −dg/dλ = Σ_{free i} a_i²
      for (int i = 0; i < N; ++i)
        if (v_mid(i) > lo(i) && v_mid(i) < hi(i)) slope += a(i) * a(i);
      double lam = lam_prev;
      if (slope > 0.0) lam = lam_prev + g_prev / slope;
      if (!last) lam = std::clamp(lam, lam_prev, lam_next);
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
// Several half-planes and the box, two variables (the multi-hypothesis filter, twin_ekf.hpp).

/// Most half-planes solve_box_halfplanes_qp accepts.
inline constexpr int kMaxQpHalfPlanes = 8;

/// The half-planes a_iᵀv ≤ b_i, i < count, in fixed storage (no allocation).
struct HalfPlaneSet2 {
  std::array<Eigen::Vector2d, kMaxQpHalfPlanes> a{};
  std::array<double, kMaxQpHalfPlanes> b{};
  int count = 0;
  /// Appends aᵀv ≤ b; returns false (and ignores it) when the set is full.
  bool add(const Eigen::Vector2d& ai, double bi) {
    if (count >= kMaxQpHalfPlanes) return false;
    a[static_cast<std::size_t>(count)] = ai;
    b[static_cast<std::size_t>(count)] = bi;
    ++count;
    return true;
  }
};

struct MultiQpResult {
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  double violation = 0.0;     ///< max_i (a_iᵀv − b_i) at v (≤ 0 up to rounding when feasible); 0 when count = 0
  bool feasible = true;
  unsigned active_mask = 0;   ///< bit i: half-plane i holds with equality (to rounding) at v
};

/// min ‖v − v_ref‖²  s.t.  a_iᵀv ≤ b_i (i < count),  lo ≤ v ≤ hi,  in two variables, solved exactly by
/// active-set enumeration: the minimizer is the projection of v_ref onto the polygon, which is v_ref
/// itself, the projection onto one constraint line, or the intersection of two; every such candidate is
/// formed (1 + M + M(M−1)/2 of them for M = count + 4 lines) and the nearest feasible one is the answer.
/// With count = 1 it returns what solve_box_halfplane_qp<2> returns (tests/core/multi_qp_test.cpp).
///
/// Contract:
///  - feasible ⇔ the polygon {box ∩ half-planes} is non-empty; then v is its point nearest v_ref, inside
///    the box exactly and inside every half-plane up to rounding;
///  - infeasible ⇒ v minimizes the largest violation max_i (a_iᵀv − b_i) over the box (a 3-variable LP,
///    solved by enumerating its vertices), nearest v_ref among those; `violation` > 0. Never a NaN.
MultiQpResult solve_box_halfplanes_qp(const Eigen::Vector2d& v_ref, const HalfPlaneSet2& planes,
                                      const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);

}  // namespace relsafe
