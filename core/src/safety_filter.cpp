#include "relsafe/core/safety_filter.hpp"

namespace relsafe {

FilterOutput filter_velocity(const FilterConfig& cfg, const Vec2& v_ref, const Vec2& p_hat, double min_measured_range,
                             const Mat2& P_pp) {
  FilterOutput out;
  ConditionParams<double> c = cfg.params;
  if (cfg.family == Family::thm6 && cfg.moments_from_estimator) {
    const ErrorMoments mom = moments_from_covariance(P_pp);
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

}  // namespace relsafe
