// The exact two-variable QP over the box and k half-planes (safety_qp.hpp, solve_box_halfplanes_qp):
// against NLopt's SLSQP (strong convexity), a KKT certificate, a brute-force active-set enumeration,
// Dykstra's alternating projections and the one-half-plane solver; the least-violation fallback
// against an LP vertex enumeration; random instances (seeded loops and RapidCheck, with duplicate,
// parallel, opposite and zero rows and tiny boxes) and named degenerate ones.
#include <gtest/gtest.h>
#include <nlopt.hpp>
#include <rapidcheck/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <vector>

#include "relsafe/core/random.hpp"
#include "relsafe/core/safety_qp.hpp"
#include "relsafe/testing/generators.hpp"

namespace relsafe {
namespace {

using V2 = Eigen::Vector2d;
using Row = HalfPlane<double>;
namespace gen = relsafe::testing;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Instance {
  V2 v_ref = V2::Zero(), lo = V2(-0.5, -0.5), hi = V2(0.5, 0.5);
  std::vector<Row> planes;
  MultiQpResult solve() const { return solve_box_halfplanes_qp(v_ref, planes, lo, hi); }
};

std::string show(const Instance& q) {
  std::ostringstream os;
  os.precision(17);
  os << "v_ref = (" << q.v_ref.x() << ", " << q.v_ref.y() << "), box [" << q.lo.x() << ", " << q.hi.x() << "] x ["
     << q.lo.y() << ", " << q.hi.y() << "], rows:";
  for (const Row& h : q.planes) os << " (" << h.a.x() << ", " << h.a.y() << " | " << h.b << ")";
  return os.str();
}

double raw_max(const Instance& q, const V2& v) {
  double g = q.planes.empty() ? 0.0 : -kInf;
  for (const Row& h : q.planes) g = std::max(g, h.a.dot(v) - h.b);
  return g;
}
/// max over the non-zero rows of (aᵀv − b)/‖a‖ (−∞ without any).
double normalized_max(const Instance& q, const V2& v) {
  double g = -kInf;
  for (const Row& h : q.planes)
    if (h.a.squaredNorm() > 0.0) g = std::max(g, (h.a.dot(v) - h.b) / h.a.norm());
  return g;
}
bool in_box(const Instance& q, const V2& v) {
  return (v.array() >= q.lo.array()).all() && (v.array() <= q.hi.array()).all();
}
bool zero_row_fails(const Instance& q) {
  for (const Row& h : q.planes)
    if (h.a.squaredNorm() == 0.0 && h.b < 0.0) return true;
  return false;
}
/// Non-zero rows with b_i + shift·‖a_i‖ (the polygon shifted outwards by `shift`).
std::vector<Row> shifted_nonzero_rows(const Instance& q, double shift) {
  std::vector<Row> out;
  for (const Row& h : q.planes)
    if (h.a.squaredNorm() > 0.0) out.push_back({h.a, h.b + shift * h.a.norm()});
  return out;
}
std::vector<Row> box_rows(const Instance& q) {
  return {{V2(-1, 0), -q.lo.x()}, {V2(1, 0), q.hi.x()}, {V2(0, -1), -q.lo.y()}, {V2(0, 1), q.hi.y()}};
}

// ---- oracles ----------------------------------------------------------------------------------------------

/// t* = min over the box of the largest normalized violation: the LP min t s.t. n_iᵀv − t ≤ c_i, box, by
/// enumerating its vertices (three active rows). −∞ without non-zero rows.
double lp_least_violation(const Instance& q) {
  struct R3 {
    Eigen::Vector3d c;
    double d;
  };
  std::vector<R3> rows;
  for (const Row& h : shifted_nonzero_rows(q, 0.0)) {
    const double n = h.a.norm();
    rows.push_back({Eigen::Vector3d(h.a.x() / n, h.a.y() / n, -1.0), h.b / n});
  }
  if (rows.empty()) return -kInf;
  for (const Row& b : box_rows(q)) rows.push_back({Eigen::Vector3d(b.a.x(), b.a.y(), 0.0), b.b});
  double best = kInf;
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = i + 1; j < rows.size(); ++j)
      for (std::size_t k = j + 1; k < rows.size(); ++k) {
        Eigen::Matrix3d A;
        A << rows[i].c.transpose(), rows[j].c.transpose(), rows[k].c.transpose();
        if (std::abs(A.determinant()) < 1e-12) continue;
        const Eigen::Vector3d x = A.lu().solve(Eigen::Vector3d(rows[i].d, rows[j].d, rows[k].d));
        const V2 v = x.head<2>();
        if ((v.array() < q.lo.array() - 1e-12).any() || (v.array() > q.hi.array() + 1e-12).any()) continue;
        best = std::min(best, normalized_max(q, v.cwiseMax(q.lo).cwiseMin(q.hi)));
      }
  return best;
}

/// The point of {box ∩ rows} nearest v_ref by brute-force active-set enumeration (v_ref, its projection
/// onto every line, every intersection of two lines; the nearest feasible candidate), or nothing.
std::optional<V2> enumerate_nearest(const Instance& q, const std::vector<Row>& rows, double tol) {
  std::vector<Row> lines = rows;
  for (const Row& b : box_rows(q)) lines.push_back(b);
  auto feasible = [&](const V2& v) {
    if ((v.array() < q.lo.array() - tol).any() || (v.array() > q.hi.array() + tol).any()) return false;
    for (const Row& h : rows)
      if (h.a.dot(v) - h.b > tol * (1.0 + h.a.norm())) return false;
    return true;
  };
  std::optional<V2> best;
  double best_cost = kInf;
  auto consider = [&](const V2& v) {
    if (!v.allFinite() || !feasible(v)) return;
    const double c = (v - q.v_ref).squaredNorm();
    if (c < best_cost) {
      best_cost = c;
      best = v;
    }
  };
  consider(q.v_ref);
  for (const Row& l : lines) consider(q.v_ref - ((l.a.dot(q.v_ref) - l.b) / l.a.squaredNorm()) * l.a);
  for (std::size_t i = 0; i < lines.size(); ++i)
    for (std::size_t j = i + 1; j < lines.size(); ++j) {
      const Row &p = lines[i], &r = lines[j];
      const double det = p.a.x() * r.a.y() - p.a.y() * r.a.x();
      if (std::abs(det) < 1e-14 * p.a.norm() * r.a.norm()) continue;
      consider(V2((p.b * r.a.y() - r.b * p.a.y()) / det, (p.a.x() * r.b - r.a.x() * p.b) / det));
    }
  return best;
}

/// NLopt's SLSQP on min ‖v − v_ref‖² s.t. rows, box, from the clipped reference (restarted when it stops
/// "roundoff-limited", as in safety_qp_test.cpp).
V2 nlopt_solve(const Instance& q) {
  struct Data {
    const Instance* q;
    std::size_t i;
  };
  std::vector<Data> rows;
  for (std::size_t i = 0; i < q.planes.size(); ++i) rows.push_back({&q, i});
  nlopt::opt opt(nlopt::LD_SLSQP, 2);
  opt.set_lower_bounds({q.lo.x(), q.lo.y()});
  opt.set_upper_bounds({q.hi.x(), q.hi.y()});
  opt.set_min_objective(
      [](unsigned, const double* x, double* grad, void* data) {
        const Instance* instance = static_cast<const Instance*>(data);
        const double dx = x[0] - instance->v_ref.x(), dy = x[1] - instance->v_ref.y();
        if (grad) {
          grad[0] = 2 * dx;
          grad[1] = 2 * dy;
        }
        return dx * dx + dy * dy;
      },
      const_cast<Instance*>(&q));
  for (Data& d : rows)
    opt.add_inequality_constraint(
        [](unsigned, const double* x, double* grad, void* data) {
          const auto* row = static_cast<const Data*>(data);
          const Row& h = row->q->planes[row->i];
          if (grad) {
            grad[0] = h.a.x();
            grad[1] = h.a.y();
          }
          return h.a.x() * x[0] + h.a.y() * x[1] - h.b;
        },
        &d, 1e-13);
  opt.set_xtol_abs(1e-13);
  opt.set_ftol_abs(1e-16);
  opt.set_maxeval(4000);
  const V2 x0 = q.v_ref.cwiseMax(q.lo).cwiseMin(q.hi);
  std::vector<double> x{x0.x(), x0.y()};
  double f = 0.0, f_prev = kInf;
  for (int attempt = 0; attempt < 6; ++attempt) {
    bool normal = true;
    try {
      opt.optimize(x, f);
    } catch (const nlopt::roundoff_limited&) {
      normal = false;
      f = (V2(x[0], x[1]) - q.v_ref).squaredNorm();
    }
    if (normal && f >= f_prev - 1e-15) break;
    f_prev = f;
  }
  return V2(x[0], x[1]);
}

/// KKT certificate at v: multipliers λ_i ≥ 0 of the half-planes tight at v (to `tol`) and μ ≥ 0 of the
/// tight box sides with 2(v_ref − v) = Σ λ_i a_i + Σ μ_j e_j (a Carathéodory subset of at most two
/// columns suffices in 2-D, so subsets of size ≤ 2 are enumerated). Returns λ (0 for rows not used) or
/// nothing when no certificate exists.
std::optional<std::vector<double>> kkt_multipliers(const Instance& q, const V2& v, double tol) {
  struct Col {
    V2 n;
    int row;  // −1: a box side
  };
  std::vector<Col> cols;
  for (std::size_t i = 0; i < q.planes.size(); ++i) {
    const Row& h = q.planes[i];
    if (h.a.squaredNorm() > 0.0 && std::abs(h.a.dot(v) - h.b) <= tol * (1.0 + h.a.norm()))
      cols.push_back({h.a, static_cast<int>(i)});
  }
  for (int c = 0; c < 2; ++c) {
    if (v(c) <= q.lo(c) + tol) cols.push_back({-V2::Unit(c), -1});
    if (v(c) >= q.hi(c) - tol) cols.push_back({V2::Unit(c), -1});
  }
  const V2 r = 2.0 * (q.v_ref - v);
  const double scale = 1.0 + r.norm();
  std::vector<double> lambda(q.planes.size(), 0.0);
  if (r.norm() <= tol * scale) return lambda;
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const V2& n = cols[i].n;
    const double s = r.dot(n) / n.squaredNorm();
    if (s >= 0.0 && (r - s * n).norm() <= 1e-7 * scale) {
      if (cols[i].row >= 0) lambda[static_cast<std::size_t>(cols[i].row)] = s;
      return lambda;
    }
    for (std::size_t j = i + 1; j < cols.size(); ++j) {
      Eigen::Matrix2d M;
      M << n, cols[j].n;
      if (std::abs(M.determinant()) < 1e-12 * n.norm() * cols[j].n.norm()) continue;
      const V2 s2 = M.lu().solve(r);
      if (s2.minCoeff() < -1e-9 * scale || (M * s2 - r).norm() > 1e-7 * scale) continue;
      if (cols[i].row >= 0) lambda[static_cast<std::size_t>(cols[i].row)] = std::max(s2(0), 0.0);
      if (cols[j].row >= 0) lambda[static_cast<std::size_t>(cols[j].row)] = std::max(s2(1), 0.0);
      return lambda;
    }
  }
  return std::nullopt;
}

// ---- the checks every instance passes -------------------------------------------------------------------

/// Everything the contract says about one instance; `use_nlopt` adds the SLSQP comparison on instances
/// whose polygon is not a sliver. Returns the result for further checks.
MultiQpResult check_instance(const Instance& q, bool use_nlopt) {
  RC_LOG() << show(q) << "\n";
  MultiQpResult r = q.solve();
  RC_ASSERT(r.v.allFinite());
  RC_ASSERT(std::isfinite(r.violation) && std::isfinite(r.least_violation));
  RC_ASSERT(in_box(q, r.v));
  RC_ASSERT(r.violation == raw_max(q, r.v));
  const double t_star = lp_least_violation(q);  // −∞ without non-zero rows
  const bool zero_fails = zero_row_fails(q);
  RC_TAG(r.feasible() ? "optimal" : "infeasible");
  if (zero_fails) RC_ASSERT(!r.feasible());
  if (!zero_fails && t_star < -1e-9) RC_ASSERT(r.feasible());
  if (t_star > 1e-9) RC_ASSERT(!r.feasible());
  const std::vector<Row> rows = shifted_nonzero_rows(q, 0.0);
  if (r.feasible() || (zero_fails && t_star <= 0.0)) {
    // Inside every half-plane (up to rounding) and the nearest such point.
    for (const Row& h : rows) RC_ASSERT(h.a.dot(r.v) - h.b <= 1e-12 * (1.0 + h.a.norm()));
    RC_ASSERT(r.least_violation == 0.0);
    const std::optional<std::vector<double>> lambda = kkt_multipliers(q, r.v, 1e-9);
    RC_ASSERT(lambda.has_value());
    const std::optional<V2> brute = enumerate_nearest(q, rows, 1e-12);
    if (brute) RC_ASSERT((*brute - r.v).norm() <= 1e-7);
    if (use_nlopt && t_star < -1e-3) {
      const V2 v_nl = nlopt_solve(q);
      RC_LOG() << "exact " << r.v.transpose() << " nlopt " << v_nl.transpose() << "\n";
      // f(v) = ‖v − v_ref‖² is strongly convex with modulus 2 and 2(v_ref − v*) = Σ λ_i a_i + (box terms),
      // so for every v in the box f(v) − f(v*) ≥ ‖v − v*‖² − Σ λ_i (a_iᵀv − b_i)⁺. Applied to NLopt's point:
      // the exact solution may be no farther from it than NLopt's own suboptimality allows.
      const double f_exact = (r.v - q.v_ref).squaredNorm(), f_nl = (v_nl - q.v_ref).squaredNorm();
      double excess = 0.0;
      for (std::size_t i = 0; i < q.planes.size(); ++i)
        excess += (*lambda)[i] * std::max(0.0, q.planes[i].a.dot(v_nl) - q.planes[i].b);
      RC_ASSERT((r.v - v_nl).squaredNorm() <= f_nl - f_exact + excess + 1e-12);
    }
  } else {
    RC_ASSERT(!r.feasible());
    RC_ASSERT(r.violation > 0.0);
    if (!rows.empty() && t_star > 1e-9) {
      // The least largest normalized violation (against the LP's vertices), attained at v ...
      RC_ASSERT(r.least_violation > 0.0);
      RC_ASSERT(std::abs(r.least_violation - t_star) <= 1e-9 * (1.0 + t_star));
      RC_ASSERT(std::abs(normalized_max(q, r.v) - r.least_violation) <= 1e-12 * (1.0 + t_star));
      // ... and the point nearest v_ref among the least-violating ones: the brute-force projection onto the
      // polygon shifted by t* + δ, a sliver around them whose length is δ over the sine of the angle
      // between its rows (hence the tolerances: 1/sin stays below 10⁴ in these draws).
      const std::optional<V2> brute = enumerate_nearest(q, shifted_nonzero_rows(q, t_star + 1e-11), 1e-13);
      RC_ASSERT(brute.has_value());
      RC_ASSERT((*brute - r.v).norm() <= 1e-6);
      RC_ASSERT((r.v - q.v_ref).norm() <= (*brute - q.v_ref).norm() + 1e-6);
    }
  }
  return r;
}

// ---- random instances -------------------------------------------------------------------------------------

/// Random rows, about a quarter of them copies of an earlier row (duplicate, parallel, opposite), a few zero
/// rows; sometimes a tiny box. Half of the instances have every row at a margin ≥ −0.1‖a‖ from a random
/// point c of the box (mostly feasible, also for large k); the others have arbitrary offsets.
Instance random_instance(int k) {
  Instance q;
  if (*gen::uniform_index(8) == 0) {
    const V2 c(*gen::symmetric_real(0.5), *gen::symmetric_real(0.5));
    const double w = std::pow(10.0, -*gen::real_in(3.0, 9.0));
    q.lo = c - V2(w, w * *gen::real_in(0.1, 1.0));
    q.hi = c + V2(w * *gen::real_in(0.1, 1.0), w);
  } else {
    q.lo = V2(*gen::real_in(-1.0, -0.05), *gen::real_in(-1.0, -0.05));
    q.hi = V2(*gen::real_in(0.05, 1.0), *gen::real_in(0.05, 1.0));
  }
  q.v_ref = V2(*gen::symmetric_real(1.5), *gen::symmetric_real(1.5));
  const bool around_c = *gen::uniform_index(2) == 0;
  const V2 c(*gen::real_in(q.lo.x(), q.hi.x()), *gen::real_in(q.lo.y(), q.hi.y()));
  const auto offset = [&](const V2& a) {
    return around_c ? a.dot(c) + a.norm() * *gen::real_in(-0.1, 1.0) : *gen::symmetric_real(1.0);
  };
  for (int i = 0; i < k; ++i) {
    const int kind = *gen::uniform_index(16);
    if (i > 0 && kind < 4) {
      const Row& p = q.planes[static_cast<std::size_t>(*gen::uniform_index(i))];
      const double s = *gen::real_in(0.25, 4.0);
      if (kind == 0) q.planes.push_back(p);  // duplicate
      if (kind == 1) q.planes.push_back({s * p.a, around_c ? s * p.b : s * p.b + *gen::symmetric_real(0.5)});
      if (kind == 2) q.planes.push_back({-s * p.a, offset(-s * p.a)});  // opposite: a strip (or nothing)
      if (kind == 3 && !around_c) q.planes.push_back({-s * p.a, -s * p.b - *gen::real_in(0.0, 0.5)});  // nothing
      if (kind == 3 && around_c) q.planes.push_back({s * p.a, s * p.b + *gen::real_in(0.0, 0.5)});     // looser
      continue;
    }
    if (kind == 4) {
      q.planes.push_back({V2::Zero(), around_c ? *gen::real_in(0.0, 0.2) : *gen::symmetric_real(0.2)});
      continue;
    }
    const V2 a(*gen::uniform_index(6) == 0 ? 0.0 : *gen::symmetric_real(3.0), *gen::symmetric_real(3.0));
    q.planes.push_back({a, offset(a)});
  }
  return q;
}

RC_GTEST_PROP(MultiHalfPlaneQp, RandomInstancesAgainstTheOracles, ()) {
  check_instance(random_instance(*gen::uniform_index(10)), true);
}

RC_GTEST_PROP(MultiHalfPlaneQp, ManyHalfPlanesAgainstTheOracles, ()) {
  const int k = 10 + *gen::uniform_index(kMaxQpHalfPlanes - 9);  // up to the capacity
  check_instance(random_instance(k), k <= 24);
}

// Instances built so that the optimum is a vertex of two half-planes inside the box.
RC_GTEST_PROP(MultiHalfPlaneQp, VertexSolutions, ()) {
  Instance q;
  q.lo = V2(-1.0, -1.0);
  q.hi = V2(1.0, 1.0);
  const V2 x(*gen::symmetric_real(0.7), *gen::symmetric_real(0.7));
  const double th0 = *gen::heading(), dth = *gen::real_in(0.2, 2.8);
  const V2 a0(std::cos(th0), std::sin(th0)), a1(std::cos(th0 + dth), std::sin(th0 + dth));
  q.planes = {{a0, a0.dot(x)}, {a1, a1.dot(x)}};
  // v_ref in the cone x + λ0 a0 + λ1 a1 (λ ≥ 0): the projection is x.
  q.v_ref = x + *gen::real_in(0.01, 1.0) * a0 + *gen::real_in(0.01, 1.0) * a1;
  for (int i = 0, extra = *gen::uniform_index(6); i < extra; ++i) {
    const double th = *gen::heading();
    const V2 a(std::cos(th), std::sin(th));
    q.planes.push_back({a, a.dot(x) + *gen::real_in(0.0, 1.0)});  // extra rows that x satisfies
  }
  const MultiQpResult r = check_instance(q, true);
  RC_ASSERT(r.feasible());
  RC_ASSERT((r.v - x).norm() <= 1e-12);
  RC_ASSERT((r.active_mask & 3u) == 3u);
}

TEST(MultiHalfPlaneQp, OneHalfPlaneMatchesTheSingleSolver) {
  Rng rng(1);
  for (int trial = 0; trial < 5000; ++trial) {
    const V2 lo(rng.uniform(-1.0, -0.1), rng.uniform(-1.0, -0.1)), hi(rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0));
    const V2 v_ref(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5));
    const Row h{V2(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)), rng.uniform(-1.0, 1.0)};
    const MultiQpResult m = solve_box_halfplanes_qp(v_ref, std::span(&h, 1), lo, hi);
    const QpResult<2> s = solve_box_halfplane_qp<2>(v_ref, h.a, h.b, lo, hi);
    ASSERT_EQ(m.feasible(), s.feasible) << "trial " << trial;
    ASSERT_LT((m.v - s.v).norm(), 1e-9) << "trial " << trial << " multi " << m.v.transpose() << " single "
                                        << s.v.transpose();
    if (!s.feasible) {
      ASSERT_NEAR(m.least_violation, s.violation / h.a.norm(), 1e-12);
    }
  }
}

/// Dykstra's algorithm: the projection of v_ref onto the intersection of the box and the half-planes.
V2 dykstra(const Instance& q, int iters = 20000) {
  const std::size_t m = q.planes.size() + 1;
  std::vector<V2> inc(m, V2::Zero());
  V2 x = q.v_ref;
  for (int it = 0; it < iters; ++it)
    for (std::size_t j = 0; j < m; ++j) {
      const V2 y = x + inc[j];
      V2 p;
      if (j == q.planes.size()) {
        p = y.cwiseMax(q.lo).cwiseMin(q.hi);
      } else {
        const Row& h = q.planes[j];
        const double g = h.a.dot(y) - h.b;
        p = g > 0.0 ? V2(y - (g / h.a.squaredNorm()) * h.a) : y;
      }
      inc[j] = y - p;
      x = p;
    }
  return x;
}

Instance seeded_instance(Rng& rng, int k) {
  Instance q;
  q.lo = V2(rng.uniform(-1.0, -0.1), rng.uniform(-1.0, -0.1));
  q.hi = V2(rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0));
  q.v_ref = V2(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5));
  for (int i = 0; i < k; ++i)
    q.planes.push_back({V2(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)), rng.uniform(-1.0, 1.0)});
  return q;
}

TEST(MultiHalfPlaneQp, FeasibleInstancesMatchDykstraAndAreOptimal) {
  Rng rng(2);
  int feasible = 0, binding_two = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Instance q = seeded_instance(rng, 2 + trial % 5);
    const MultiQpResult m = q.solve();
    if (!m.feasible()) continue;
    ++feasible;
    for (const Row& h : q.planes) ASSERT_LE(h.a.dot(m.v) - h.b, 1e-12) << "trial " << trial;
    ASSERT_TRUE(in_box(q, m.v));
    ASSERT_LE(m.violation, 1e-12);
    const V2 d = dykstra(q);
    ASSERT_LT((m.v - d).norm(), 1e-6) << "trial " << trial << " exact " << m.v.transpose() << " dykstra "
                                      << d.transpose();
    // No sampled feasible point is closer to v_ref.
    const double best = (m.v - q.v_ref).squaredNorm();
    for (int s = 0; s < 200; ++s) {
      const V2 v(rng.uniform(q.lo.x(), q.hi.x()), rng.uniform(q.lo.y(), q.hi.y()));
      bool ok = true;
      for (const Row& h : q.planes) ok = ok && h.a.dot(v) <= h.b;
      if (ok) {
        ASSERT_GE((v - q.v_ref).squaredNorm(), best - 1e-12);
      }
    }
    binding_two += std::popcount(m.active_mask) >= 2 ? 1 : 0;
  }
  EXPECT_GT(feasible, 75);
  EXPECT_GT(binding_two, 5) << "vertex solutions (two active half-planes) must be exercised";
}

TEST(MultiHalfPlaneQp, InfeasibleMinimizesTheLargestNormalizedViolation) {
  Rng rng(3);
  int infeasible = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const Instance q = seeded_instance(rng, 2 + trial % 4);
    const MultiQpResult m = q.solve();
    if (m.feasible()) continue;
    ++infeasible;
    ASSERT_GT(m.violation, 0.0);
    ASSERT_GT(m.least_violation, 0.0);
    ASSERT_TRUE(in_box(q, m.v));
    ASSERT_NEAR(normalized_max(q, m.v), m.least_violation, 1e-12);
    // A fine grid never does better (up to the grid's resolution).
    double grid_best = 1e300;
    for (int i = 0; i <= 100; ++i)
      for (int j = 0; j <= 100; ++j)
        grid_best = std::min(grid_best, normalized_max(q, V2(q.lo.x() + (q.hi.x() - q.lo.x()) * i / 100.0,
                                                             q.lo.y() + (q.hi.y() - q.lo.y()) * j / 100.0)));
    ASSERT_LE(m.least_violation, grid_best + 1e-12) << "trial " << trial;
    ASSERT_NEAR(m.least_violation, lp_least_violation(q), 1e-12) << "trial " << trial;
  }
  EXPECT_GT(infeasible, 50);
}

// ---- named cases ------------------------------------------------------------------------------------------

Instance named(std::vector<Row> rows, V2 v_ref) {
  Instance q;
  q.planes = std::move(rows);
  q.v_ref = v_ref;
  return q;
}

TEST(MultiHalfPlaneQp, NoHalfPlaneClipsTheReference) {
  const MultiQpResult r = named({}, V2(2.0, -2.0)).solve();
  EXPECT_TRUE(r.feasible());
  EXPECT_EQ(r.v, V2(0.5, -0.5));
  EXPECT_EQ(r.violation, 0.0);
}

TEST(MultiHalfPlaneQp, ReferenceInsideOnAnEdgeAndAtAVertex) {
  // The triangle x ≤ 0.3, y ≤ 0.2, −x − y ≤ 0.1 (with the box).
  const std::vector<Row> tri{{V2(1, 0), 0.3}, {V2(0, 1), 0.2}, {V2(-1, -1), 0.1}};
  for (const V2& v_ref : {V2(0.1, 0.0), V2(0.3, 0.0), V2(0.3, 0.2), V2(-0.3, 0.2), V2(0.3, -0.4)}) {
    const MultiQpResult r = named(tri, v_ref).solve();
    EXPECT_TRUE(r.feasible()) << v_ref.transpose();
    EXPECT_EQ(r.v, v_ref) << "an admissible reference is returned unchanged";
  }
  EXPECT_EQ(named(tri, V2(0.3, 0.2)).solve().active_mask, 3u);  // the vertex: two tight rows
  EXPECT_EQ(named(tri, V2(0.3, 0.0)).solve().active_mask, 1u);  // the edge: one
  EXPECT_EQ(named(tri, V2(0.1, 0.0)).solve().active_mask, 0u);  // inside: none
  // Beyond the vertex, inside its normal cone: the vertex itself.
  const MultiQpResult c = named(tri, V2(0.45, 0.4)).solve();
  EXPECT_NEAR((c.v - V2(0.3, 0.2)).norm(), 0.0, 1e-15);
  // Beyond an edge: the projection onto it.
  const MultiQpResult e = named(tri, V2(0.45, 0.0)).solve();
  EXPECT_NEAR((e.v - V2(0.3, 0.0)).norm(), 0.0, 1e-15);
}

TEST(MultiHalfPlaneQp, DuplicateAndParallelHalfPlanes) {
  const V2 v_ref(0.2, 0.4);
  const MultiQpResult one = named({{V2(1, 2), 0.3}}, v_ref).solve();
  // The same row three times, or scaled copies of it: the same answer; a parallel looser row changes nothing.
  for (const auto& rows : std::vector<std::vector<Row>>{{{V2(1, 2), 0.3}, {V2(1, 2), 0.3}, {V2(1, 2), 0.3}},
                                                        {{V2(1, 2), 0.3}, {V2(3, 6), 0.9}, {V2(0.1, 0.2), 0.03}},
                                                        {{V2(1, 2), 0.3}, {V2(2, 4), 0.9}}}) {
    const MultiQpResult r = named(rows, v_ref).solve();
    EXPECT_TRUE(r.feasible());
    EXPECT_NEAR((r.v - one.v).norm(), 0.0, 1e-15);
  }
  // A parallel tighter row is the one that binds.
  const MultiQpResult t = named({{V2(1, 2), 0.3}, {V2(2, 4), 0.2}}, v_ref).solve();
  EXPECT_NEAR(V2(1, 2).dot(t.v), 0.1, 1e-15);
  EXPECT_EQ(t.active_mask, 2u);
}

TEST(MultiHalfPlaneQp, OppositeHalfPlanesFormAStripOrNothing) {
  // 0.1 ≤ y ≤ 0.2: the strip; v_ref below it goes to its lower edge.
  const MultiQpResult s = named({{V2(0, -1), -0.1}, {V2(0, 1), 0.2}}, V2(0.3, -0.4)).solve();
  EXPECT_TRUE(s.feasible());
  EXPECT_NEAR((s.v - V2(0.3, 0.1)).norm(), 0.0, 1e-15);
  // The degenerate strip y = 0.1 (a line): still feasible.
  const MultiQpResult l = named({{V2(0, -1), -0.1}, {V2(0, 1), 0.1}}, V2(0.3, -0.4)).solve();
  EXPECT_TRUE(l.feasible());
  EXPECT_NEAR((l.v - V2(0.3, 0.1)).norm(), 0.0, 1e-15);
  // y ≥ 0.2 and y ≤ 0.1: empty; every point with y = 0.15 violates both by 0.05, the nearest to v_ref is x = 0.3.
  const MultiQpResult e = named({{V2(0, -1), -0.2}, {V2(0, 1), 0.1}}, V2(0.3, -0.4)).solve();
  EXPECT_FALSE(e.feasible());
  EXPECT_EQ(e.status, QpStatus::infeasible);
  EXPECT_NEAR(e.least_violation, 0.05, 1e-15);
  EXPECT_NEAR((e.v - V2(0.3, 0.15)).norm(), 0.0, 1e-15);
  // Normalized: the same strip with the upper row scaled by 4 has the same least-violating point.
  const MultiQpResult e4 = named({{V2(0, -1), -0.2}, {V2(0, 4), 0.4}}, V2(0.3, -0.4)).solve();
  EXPECT_NEAR((e4.v - e.v).norm(), 0.0, 1e-15);
  EXPECT_NEAR(e4.violation, 0.2, 1e-15) << "raw: 4 · 0.05";
}

TEST(MultiHalfPlaneQp, EmptyPolygonAgainstTheBox) {
  // x ≥ 0.7 with the box [−0.5, 0.5]²: the least violating input is x = 0.5, y = clip(v_ref).
  const MultiQpResult r = named({{V2(-2, 0), -1.4}}, V2(0.0, 0.3)).solve();
  EXPECT_FALSE(r.feasible());
  EXPECT_EQ(r.v, V2(0.5, 0.3));
  EXPECT_NEAR(r.least_violation, 0.2, 1e-15);
  EXPECT_NEAR(r.violation, 0.4, 1e-15);
  // Three rows around the box's corner region that no point satisfies: x ≥ 0.6, y ≥ 0.6, x + y ≤ 0.
  const Instance q = named({{V2(-1, 0), -0.6}, {V2(0, -1), -0.6}, {V2(1, 1), 0.0}}, V2(0, 0));
  const MultiQpResult m = q.solve();
  EXPECT_FALSE(m.feasible());
  EXPECT_NEAR(m.least_violation, lp_least_violation(q), 1e-15);
}

TEST(MultiHalfPlaneQp, ZeroRows) {
  // b ≥ 0 admits everything; b < 0 is infeasible everywhere with violation −b, and v is then chosen by the others.
  EXPECT_TRUE(named({{V2::Zero(), 0.0}}, V2(0.1, 0.2)).solve().feasible());
  const MultiQpResult rz = named({{V2::Zero(), -0.25}}, V2(0.1, 0.2)).solve();
  EXPECT_FALSE(rz.feasible());
  EXPECT_DOUBLE_EQ(rz.violation, 0.25);
  EXPECT_EQ(rz.least_violation, 0.0);
  EXPECT_EQ(rz.v, V2(0.1, 0.2)) << "all inputs violate equally: the nearest is v_ref";
  const MultiQpResult rz2 = named({{V2::Zero(), -0.25}, {V2(1, 0), 0.0}}, V2(0.1, 0.2)).solve();
  EXPECT_FALSE(rz2.feasible());
  EXPECT_EQ(rz2.v, V2(0.0, 0.2));
}

TEST(MultiHalfPlaneQp, ThePolygonIsOneCornerOfTheBox) {
  const MultiQpResult rc = named({{V2(-1, 0), -0.5}, {V2(0, -1), -0.5}}, V2(-1, -1)).solve();
  EXPECT_TRUE(rc.feasible());
  EXPECT_EQ(rc.v, V2(0.5, 0.5));
  // A pose and its mirror twin ahead and behind: v_y is squeezed from both sides.
  const MultiQpResult tw = named({{V2(0.0, -1.5), 0.1}, {V2(0.0, 1.5), 0.1}}, V2(0.2, -0.4)).solve();
  EXPECT_TRUE(tw.feasible());
  EXPECT_NEAR(tw.v.x(), 0.2, 1e-15);
  EXPECT_NEAR(tw.v.y(), -0.1 / 1.5, 1e-15);
  EXPECT_EQ(tw.active_mask, 1u);
}

TEST(MultiHalfPlaneQp, TinyBoxes) {
  for (const double w : {1e-6, 1e-9, 1e-12, 0.0}) {
    Instance q = named({{V2(1, 1), 0.2}, {V2(-1, 2), 0.1}}, V2(1.0, 1.0));
    q.lo = V2(0.05, 0.05);
    q.hi = q.lo + V2(w, w);
    const MultiQpResult r = q.solve();
    EXPECT_TRUE(r.feasible()) << w;
    EXPECT_TRUE(in_box(q, r.v)) << w;
    EXPECT_EQ(r.v, q.hi) << w;            // the box's corner nearest v_ref is admissible
    q.planes.push_back({V2(1, 0), 0.0});  // x ≤ 0 misses the box: infeasible, x at the box's left side
    const MultiQpResult s = q.solve();
    EXPECT_FALSE(s.feasible()) << w;
    EXPECT_EQ(s.v, V2(q.lo.x(), q.hi.y())) << w;
    EXPECT_NEAR(s.least_violation, 0.05, 1e-15) << w;
  }
}

TEST(MultiHalfPlaneQp, HugeK) {
  // kMaxQpHalfPlanes tangents of the circle ‖v‖ = 0.3: the projection of v_ref onto that polygon.
  std::vector<Row> rows;
  for (int i = 0; i < kMaxQpHalfPlanes; ++i) {
    const double th = 2.0 * std::numbers::pi * i / kMaxQpHalfPlanes;
    rows.push_back({V2(std::cos(th), std::sin(th)), 0.3});
  }
  for (const V2& v_ref : {V2(0.0, 0.0), V2(2.0, 0.0), V2(0.4, 0.41), V2(-3.0, 1.0)}) {
    const Instance q = named(rows, v_ref);
    const MultiQpResult r = q.solve();
    EXPECT_TRUE(r.feasible());
    const std::optional<V2> brute = enumerate_nearest(q, rows, 1e-12);
    ASSERT_TRUE(brute.has_value());
    EXPECT_NEAR((r.v - *brute).norm(), 0.0, 1e-12) << v_ref.transpose();
  }
  // Half of them with their opposites pushed to ‖v‖ ≥ 0.35: empty; every direction is violated by 0.35 at
  // v = 0 and more elsewhere.
  std::vector<Row> both;
  for (int i = 0; i < kMaxQpHalfPlanes; i += 2) {
    both.push_back(rows[static_cast<std::size_t>(i)]);
    both.push_back({-rows[static_cast<std::size_t>(i)].a, -0.35});
  }
  const Instance e = named(both, V2(0.1, 0.0));
  const MultiQpResult re = e.solve();
  EXPECT_FALSE(re.feasible());
  EXPECT_NEAR(re.least_violation, lp_least_violation(e), 1e-12);
  EXPECT_NEAR(re.least_violation, 0.35, 1e-12);
  EXPECT_NEAR(re.v.norm(), 0.0, 1e-12);
  // One more than the capacity is refused.
  rows.push_back({V2(1, 0), 0.0});
  const MultiQpResult over = named(rows, V2(2.0, 0.0)).solve();
  EXPECT_EQ(over.status, QpStatus::over_capacity);
  EXPECT_FALSE(over.feasible());
  EXPECT_EQ(over.v, V2(0.5, 0.0));
}

TEST(MultiHalfPlaneQp, StatusNames) {
  EXPECT_EQ(qp_status_name(QpStatus::optimal), "optimal");
  EXPECT_EQ(qp_status_name(QpStatus::infeasible), "infeasible");
  EXPECT_EQ(qp_status_name(QpStatus::over_capacity), "over_capacity");
}

}  // namespace
}  // namespace relsafe
