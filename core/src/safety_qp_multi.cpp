// Exact two-variable QP with several half-planes and a box (safety_qp.hpp, solve_box_halfplanes_qp).
#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "relsafe/core/safety_qp.hpp"

namespace relsafe {
namespace {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxLines = kMaxQpHalfPlanes + 4;

struct Line {
  V2 a;
  double b;  // aᵀv ≤ b
};

/// Rounding allowance for aᵀv − b evaluated in double at v.
double slack_tol(const V2& a, double b, const V2& v) {
  return 64.0 * kEps * (std::abs(b) + std::abs(a.x() * v.x()) + std::abs(a.y() * v.y()));
}

bool in_box(const V2& v, const V2& lo, const V2& hi) {
  for (int i = 0; i < 2; ++i) {
    const double tol = 64.0 * kEps * (std::abs(lo(i)) + std::abs(hi(i)) + std::abs(v(i)));
    if (!(v(i) >= lo(i) - tol && v(i) <= hi(i) + tol)) return false;
  }
  return true;
}

bool admits(const HalfPlaneSet2& hp, const V2& v, double shift) {
  for (int i = 0; i < hp.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double b = hp.b[k] + shift;
    if (hp.a[k].dot(v) - b > slack_tol(hp.a[k], b, v)) return false;
  }
  return true;
}

/// The nearest point of {box ∩ a_iᵀv ≤ b_i + shift} to v_ref by candidate enumeration (header comment),
/// or false when no candidate is feasible (the polygon is empty).
bool project_onto_polygon(const V2& v_ref, const HalfPlaneSet2& hp, double shift, const V2& lo, const V2& hi,
                          V2& out) {
  std::array<Line, kMaxLines> L;
  int m = 0;
  for (int i = 0; i < hp.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double b = hp.b[k] + shift;
    if (hp.a[k].x() == 0.0 && hp.a[k].y() == 0.0) {
      if (b < 0.0) return false;  // 0 ≤ b fails everywhere
      continue;                   // admits everything
    }
    L[static_cast<std::size_t>(m++)] = {hp.a[k], b};
  }
  L[static_cast<std::size_t>(m++)] = {V2(-1.0, 0.0), -lo.x()};
  L[static_cast<std::size_t>(m++)] = {V2(1.0, 0.0), hi.x()};
  L[static_cast<std::size_t>(m++)] = {V2(0.0, -1.0), -lo.y()};
  L[static_cast<std::size_t>(m++)] = {V2(0.0, 1.0), hi.y()};

  double best = kInf;
  auto consider = [&](const V2& v) {
    if (!std::isfinite(v.x()) || !std::isfinite(v.y())) return;
    const double cost = (v - v_ref).squaredNorm();
    if (cost >= best) return;
    if (!in_box(v, lo, hi) || !admits(hp, v, shift)) return;
    best = cost;
    out = v;
  };
  consider(v_ref);
  for (int j = 0; j < m; ++j) {  // projections onto one line
    const Line& l = L[static_cast<std::size_t>(j)];
    consider(v_ref - ((l.a.dot(v_ref) - l.b) / l.a.squaredNorm()) * l.a);
  }
  for (int j = 0; j < m; ++j) {  // vertices: two lines
    const Line& p = L[static_cast<std::size_t>(j)];
    for (int k = j + 1; k < m; ++k) {
      const Line& q = L[static_cast<std::size_t>(k)];
      const double det = p.a.x() * q.a.y() - p.a.y() * q.a.x();
      if (det == 0.0) continue;  // parallel
      consider(V2((p.b * q.a.y() - q.b * p.a.y()) / det, (p.a.x() * q.b - q.a.x() * p.b) / det));
    }
  }
  if (best == kInf) return false;
  out = out.cwiseMax(lo).cwiseMin(hi);  // the box holds exactly
  return true;
}

double max_violation(const HalfPlaneSet2& hp, const V2& v) {
  double g = -kInf;
  for (int i = 0; i < hp.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    g = std::max(g, hp.a[k].dot(v) - hp.b[k]);
  }
  return g;
}

/// min over the box of max_i (a_iᵀv − b_i): the LP min t s.t. a_iᵀv − t ≤ b_i, box, by its vertices
/// (three active rows). Returns t* and a vertex attaining it.
double least_violation(const HalfPlaneSet2& hp, const V2& lo, const V2& hi, V2& v_at) {
  struct Row {
    V3 c;
    double d;  // cᵀ(v, t) ≤ d
  };
  std::array<Row, kMaxLines> rows;
  int m = 0;
  for (int i = 0; i < hp.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    rows[static_cast<std::size_t>(m++)] = {V3(hp.a[k].x(), hp.a[k].y(), -1.0), hp.b[k]};
  }
  rows[static_cast<std::size_t>(m++)] = {V3(-1.0, 0.0, 0.0), -lo.x()};
  rows[static_cast<std::size_t>(m++)] = {V3(1.0, 0.0, 0.0), hi.x()};
  rows[static_cast<std::size_t>(m++)] = {V3(0.0, -1.0, 0.0), -lo.y()};
  rows[static_cast<std::size_t>(m++)] = {V3(0.0, 1.0, 0.0), hi.y()};
  double best = kInf;
  v_at = lo;
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j)
      for (int k = j + 1; k < m; ++k) {
        const Row& r0 = rows[static_cast<std::size_t>(i)];
        const Row& r1 = rows[static_cast<std::size_t>(j)];
        const Row& r2 = rows[static_cast<std::size_t>(k)];
        Eigen::Matrix3d A;
        A.row(0) = r0.c.transpose();
        A.row(1) = r1.c.transpose();
        A.row(2) = r2.c.transpose();
        const double det = A.determinant();
        if (std::abs(det) <= 1e-14 * (1.0 + A.cwiseAbs().maxCoeff())) continue;
        const V3 x = A.inverse() * V3(r0.d, r1.d, r2.d);
        if (!x.allFinite()) continue;
        const V2 v = x.head<2>().cwiseMax(lo).cwiseMin(hi);
        if (!in_box(x.head<2>(), lo, hi)) continue;
        const double t = max_violation(hp, v);  // re-evaluated at the (clipped) vertex
        if (t < best) {
          best = t;
          v_at = v;
        }
      }
  if (best == kInf) {  // no vertex (cannot happen with count ≥ 1); fall back to a corner
    v_at = lo;
    best = max_violation(hp, lo);
  }
  return best;
}

unsigned active_mask(const HalfPlaneSet2& hp, const V2& v) {
  unsigned mask = 0;
  for (int i = 0; i < hp.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double g = hp.a[k].dot(v) - hp.b[k];
    if (std::abs(g) <= slack_tol(hp.a[k], hp.b[k], v) + 1e-12 * hp.a[k].norm()) mask |= 1u << i;
  }
  return mask;
}

}  // namespace

MultiQpResult solve_box_halfplanes_qp(const Eigen::Vector2d& v_ref, const HalfPlaneSet2& planes,
                                      const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  MultiQpResult r;
  if (planes.count == 0) {
    r.v = v_ref.cwiseMax(lo).cwiseMin(hi);
    return r;
  }
  V2 v;
  if (project_onto_polygon(v_ref, planes, 0.0, lo, hi, v)) {
    r.v = v;
    r.violation = max_violation(planes, v);
    r.active_mask = active_mask(planes, v);
    return r;
  }
  // Empty polygon: least largest violation t*, then the point nearest v_ref among its minimizers.
  V2 v_lp;
  const double t_star = least_violation(planes, lo, hi, v_lp);
  const double shift = t_star + 1e-12 * (1.0 + std::abs(t_star));
  r.v = project_onto_polygon(v_ref, planes, shift, lo, hi, v) ? v : v_lp;
  r.violation = max_violation(planes, r.v);
  r.feasible = false;
  if (r.violation <= 0.0) {  // rounding put the point inside: it is feasible after all
    r.feasible = true;
    r.active_mask = active_mask(planes, r.v);
  }
  return r;
}

}  // namespace relsafe
