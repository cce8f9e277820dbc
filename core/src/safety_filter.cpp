#include "relsafe/core/safety_filter.hpp"

#include <limits>

namespace relsafe {

FilterOutput filter_velocity(const FilterConfig& cfg, const Vec2& v_ref, const Vec2& p_hat, double min_measured_range,
                             const Mat2& P_pp) {
  FilterOutput out;
  ConditionParams<double> c = cfg.params;
  if (cfg.family == Family::thm6 && cfg.moments_from_estimator) {
    const ErrorMoments mom = moments_from_covariance(cfg.moment_inflation * P_pp);
    c.m1 = mom.m1;
    c.m2 = mom.m2;
  }
  out.constraint = family_halfplane<double>(cfg.family, p_hat, c);
  out.active = cfg.family != Family::none && cfg.family != Family::centralized &&
               min_measured_range < cfg.activation_range;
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

HypothesesFilterOutput filter_velocity_hypotheses(const FilterConfig& cfg, const Vec2& v_ref,
                                                  std::span<const HypothesisEstimate> hypotheses,
                                                  double min_measured_range, double min_weight) {
  HypothesesFilterOutput out;
  std::size_t heaviest = 0;
  for (std::size_t i = 1; i < hypotheses.size(); ++i)
    if (hypotheses[i].weight > hypotheses[heaviest].weight) heaviest = i;
  HalfPlaneSet2 planes;
  for (std::size_t i = 0; i < hypotheses.size() && out.count < kMaxQpHalfPlanes; ++i) {
    const HypothesisEstimate& h = hypotheses[i];
    if (i != heaviest && !(h.weight >= min_weight)) continue;
    ConditionParams<double> c = cfg.params;
    if (cfg.family == Family::thm6 && cfg.moments_from_estimator) {
      const ErrorMoments mom = moments_from_covariance(cfg.moment_inflation * h.P_pp);
      c.m1 = mom.m1;
      c.m2 = mom.m2;
    }
    const HalfPlane<double> hp = family_halfplane<double>(cfg.family, h.p_hat, c);
    out.constraints[static_cast<std::size_t>(out.count)] = hp;
    out.hypothesis[static_cast<std::size_t>(out.count)] = static_cast<int>(i);
    ++out.count;
    planes.add(hp.a, hp.b);
  }
  out.active = cfg.family != Family::none && cfg.family != Family::centralized &&
               min_measured_range < cfg.activation_range && out.count > 0;
  if (!out.active) {
    out.v = cfg.box.clip(v_ref);
  } else if (out.count == 1) {  // the single-hypothesis filter, bit for bit
    const QpResult<2> qp =
        solve_box_halfplane_qp<2>(v_ref, out.constraints[0].a, out.constraints[0].b, cfg.box.lo, cfg.box.hi);
    out.v = qp.v;
    out.feasible = qp.feasible;
  } else {
    const MultiQpResult qp = solve_box_halfplanes_qp(v_ref, planes, cfg.box.lo, cfg.box.hi);
    out.v = qp.v;
    out.feasible = qp.feasible;
  }
  out.constraint_value = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < out.count; ++k)
    out.constraint_value = std::max(out.constraint_value, -out.constraints[static_cast<std::size_t>(k)].slack(out.v));
  if (out.count == 0) out.constraint_value = 0.0;
  return out;
}

}  // namespace relsafe
