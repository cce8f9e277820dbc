#include "relsafe/core/safety_filter.hpp"

#include <algorithm>
#include <limits>

namespace relsafe {

// The one-neighbour call is the hot path of the two-robot filter: its QP is inlined (flatten), so that the
// half-plane's square root and division (Thm 6) overlap the QP's work that does not need b, and QpResult
// does not go through the stack. The same operations, so the same bits.
[[gnu::flatten]] FilterOutput filter_velocity(const FilterConfig& cfg, const Vec2& v_ref, const Vec2& p_hat,
                                              double min_measured_range, const Mat2& P_pp) {
  FilterOutput out;
  out.constraint = estimate_halfplane(cfg, p_hat, P_pp, cfg.params.w);
  out.active = filter_enforces(cfg, min_measured_range);
  if (!out.active) {
    out.v = cfg.box.clip(v_ref);
  } else {
    const QpResult<2> qp = solve_box_halfplane_qp<2>(v_ref, out.constraint.a, out.constraint.b, cfg.box.lo, cfg.box.hi);
    out.v = qp.v;
    out.feasible = qp.feasible;
  }
  out.constraint_value = -out.constraint.slack(out.v);
  return out;
}

NeighbourFilterOutput filter_velocity_neighbours(const FilterConfig& cfg, const Vec2& v_ref,
                                                 std::span<const NeighbourEstimate> neighbours,
                                                 std::span<HalfPlane<double>> halfplanes) {
  RELSAFE_ASSERT(halfplanes.empty() || halfplanes.size() >= neighbours.size());
  NeighbourFilterOutput out;
  const bool keep_all = !halfplanes.empty();
  std::array<HalfPlane<double>, kMaxQpHalfPlanes> enforced;  // filled up to out.enforced
  int count = 0;
  for (std::size_t j = 0; j < neighbours.size(); ++j) {
    const NeighbourEstimate& n = neighbours[j];
    const bool on = filter_enforces(cfg, n.min_range);
    if (!on && !keep_all) continue;
    const HalfPlane<double> hp = estimate_halfplane(cfg, n.p_hat, n.P_pp, n.share);
    if (keep_all) halfplanes[j] = hp;
    if (!on) continue;
    if (count < kMaxQpHalfPlanes) enforced[static_cast<std::size_t>(count)] = hp;
    ++count;
  }
  out.enforced = count;
  out.active = count > 0;
  if (count == 0) {
    out.v = cfg.box.clip(v_ref);
    return out;
  }
  if (count > kMaxQpHalfPlanes) {  // refused: nothing is enforced (header)
    out.v = cfg.box.clip(v_ref);
    out.status = QpStatus::over_capacity;
    out.feasible = false;
    out.constraint_value = -std::numeric_limits<double>::infinity();
    for (const NeighbourEstimate& n : neighbours)
      if (filter_enforces(cfg, n.min_range))
        out.constraint_value =
            std::max(out.constraint_value, -estimate_halfplane(cfg, n.p_hat, n.P_pp, n.share).slack(out.v));
    return out;
  }
  if (count == 1) {  // the thesis's one-neighbour filter, bit for bit
    const HalfPlane<double>& h = enforced[0];
    const QpResult<2> qp = solve_box_halfplane_qp<2>(v_ref, h.a, h.b, cfg.box.lo, cfg.box.hi);
    out.v = qp.v;
    out.status = qp.feasible ? QpStatus::optimal : QpStatus::infeasible;
    const double norm = h.a.norm();  // a zero row does not count in the normalized violation
    out.least_violation = qp.feasible || norm == 0.0 ? 0.0 : qp.violation / norm;
  } else {
    const MultiQpResult qp = solve_box_halfplanes_qp(
        v_ref, std::span<const HalfPlane<double>>(enforced.data(), static_cast<std::size_t>(count)), cfg.box.lo,
        cfg.box.hi);
    out.v = qp.v;
    out.status = qp.status;
    out.least_violation = qp.least_violation;
  }
  out.feasible = out.status == QpStatus::optimal;
  out.constraint_value = -enforced[0].slack(out.v);
  for (int k = 1; k < count; ++k)
    out.constraint_value = std::max(out.constraint_value, -enforced[static_cast<std::size_t>(k)].slack(out.v));
  return out;
}

int select_filter_hypotheses(std::span<const HypothesisEstimate> hypotheses, double min_weight,
                             std::array<int, kMaxFilterHypotheses>& selected) {
  std::size_t heaviest = 0;
  for (std::size_t i = 1; i < hypotheses.size(); ++i)
    if (hypotheses[i].weight > hypotheses[heaviest].weight) heaviest = i;
  int count = 0;
  for (std::size_t i = 0; i < hypotheses.size() && count < kMaxFilterHypotheses; ++i) {
    if (i != heaviest && !(hypotheses[i].weight >= min_weight)) continue;
    selected[static_cast<std::size_t>(count++)] = static_cast<int>(i);
  }
  return count;
}

HypothesesFilterOutput filter_velocity_hypotheses(const FilterConfig& cfg, const Vec2& v_ref,
                                                  std::span<const HypothesisEstimate> hypotheses,
                                                  double min_measured_range, double min_weight) {
  HypothesesFilterOutput out;
  out.count = select_filter_hypotheses(hypotheses, min_weight, out.hypothesis);
  std::array<NeighbourEstimate, kMaxFilterHypotheses> selected;
  for (int k = 0; k < out.count; ++k) {
    const HypothesisEstimate& h = hypotheses[static_cast<std::size_t>(out.hypothesis[static_cast<std::size_t>(k)])];
    selected[static_cast<std::size_t>(k)] = {h.p_hat, h.P_pp, cfg.params.w, min_measured_range};
  }
  const auto n = static_cast<std::size_t>(out.count);
  const NeighbourFilterOutput fo = filter_velocity_neighbours(
      cfg, v_ref, std::span<const NeighbourEstimate>(selected.data(), n), std::span(out.constraints.data(), n));
  out.v = fo.v;
  out.active = fo.active;
  out.feasible = fo.feasible;
  out.constraint_value = 0.0;
  for (std::size_t k = 0; k < n; ++k)
    out.constraint_value =
        k == 0 ? -out.constraints[0].slack(out.v) : std::max(out.constraint_value, -out.constraints[k].slack(out.v));
  return out;
}

}  // namespace relsafe
