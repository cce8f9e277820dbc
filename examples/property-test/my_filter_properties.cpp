// Property tests of a safety filter written outside relsafe — here a brute-force one a user might write
// for a first experiment — with relsafe's RapidCheck generators and claim checkers
// (relsafe/verify/testing/generators.hpp). Two properties:
//   1. the filter written for Proposition 2 (4.19) keeps Nagumo's condition at the true position on the
//      boundary of C, for every estimation error ‖e‖ ≤ γ: relsafe's claim `prop2.boundary` checks it;
//   2. the naive filter that trusts the estimate (Corollary 1, (4.5)) does not: RapidCheck must find a
//      counterexample, which is how a property test shows it can fail.
// The program exits 0 when property 1 holds and property 2 is broken, 1 otherwise.
#include <rapidcheck.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include <relsafe/verify/testing/generators.hpp>

namespace {

using relsafe::Vec2;

/// The user's filter: among admissible inputs on a grid over U_ad ∩ {‖v‖ ≤ k_b}, the one closest to v_ref
/// that satisfies aᵀv ≤ b; nullopt when no grid input does. The half-plane is written here from the thesis,
/// independently of relsafe's own conditions.
std::optional<Vec2> grid_filter(const Vec2& a, double b, const Vec2& v_ref, const relsafe::VelocityBox& box,
                                double kb) {
  constexpr int kSteps = 40;
  std::optional<Vec2> best;
  for (int i = 0; i <= kSteps; ++i)
    for (int j = 0; j <= kSteps; ++j) {
      const Vec2 v(std::min(box.hi(0), box.lo(0) + (box.hi(0) - box.lo(0)) * i / kSteps),
                   std::min(box.hi(1), box.lo(1) + (box.hi(1) - box.lo(1)) * j / kSteps));
      if (v.norm() > kb || a.dot(v) > b) continue;
      if (!best || (v - v_ref).squaredNorm() < (*best - v_ref).squaredNorm()) best = v;
    }
  return best;
}

/// Proposition 2 (4.19), robot 1: p̂ᵀv ≤ w α (‖p̂‖² − 4R² − 4Rγ − γ²) − γ k_b.
std::optional<Vec2> my_prop2_filter(const relsafe::ParameterSet& ps, const Vec2& p_hat, const Vec2& v_ref) {
  const double R = ps.R, g = ps.gamma[0];
  const double b = ps.w[0] * ps.alpha * (p_hat.squaredNorm() - 4 * R * R - 4 * R * g - g * g) - g * ps.kb;
  return grid_filter(p_hat, b, v_ref, ps.limits.v, ps.kb);
}

/// Corollary 1 (4.5) at the estimate, as if it were the truth: p̂ᵀv ≤ w α (‖p̂‖² − 4R²).
std::optional<Vec2> my_naive_filter(const relsafe::ParameterSet& ps, const Vec2& p_hat, const Vec2& v_ref) {
  const double b = ps.w[0] * ps.alpha * (p_hat.squaredNorm() - 4 * ps.R * ps.R);
  return grid_filter(p_hat, b, v_ref, ps.limits.v, ps.kb);
}

/// On the boundary ‖p‖ = 2R, with ‖e‖ < γ and an admissible v_ref: when `filter` returns an input, the
/// claim `id` (admissible input admitted at p̂ ⇒ pᵀv ≤ w α h(p) = 0) holds there.
template <class Filter>
bool keeps_boundary(const char* description, relsafe::verify::ClaimId id, Filter filter) {
  return rc::check(description, [id, filter] {
    using namespace relsafe::verify::testing;
    const relsafe::ParameterSet ps = *parameter_set();
    const relsafe::verify::Claim claim = relsafe::verify::make_claim(id, ps);
    const Vec2 p = *truth_on_boundary(ps.R);
    const Vec2 e = *error_in_ball(ps.gamma[0]);
    const Vec2 v_ref = *admissible_input(ps.limits.v, ps.kb);
    const std::optional<Vec2> v = filter(ps, Vec2(p - e), v_ref);
    RC_PRE(v.has_value());  // no grid input admitted: the filter reports infeasibility, nothing to check
    const ClaimCheck c = check_claim(claim, boundary_coordinates(p, e, *v));
    RC_ASSERT(c.hypotheses_hold);   // the filter's output is admissible and admitted (up to rounding)
    RC_ASSERT(c.conclusion_holds);  // pᵀv ≤ 0 at the true position
  });
}

}  // namespace

int main() {
  using relsafe::verify::ClaimId;
  const bool prop2_holds =
      keeps_boundary("Prop 2 grid filter keeps the true boundary condition", ClaimId::prop2_boundary, my_prop2_filter);
  const bool naive_holds = keeps_boundary("naive (Cor 1) grid filter keeps the true boundary condition",
                                          ClaimId::cor1_boundary, my_naive_filter);
  std::printf("\nProp 2 filter: %s; naive filter: %s\n", prop2_holds ? "holds" : "BROKEN",
              naive_holds ? "holds (the property test missed its flaw)"
                          : "broken, as expected (the counterexample above is the one RapidCheck found)");
  return prop2_holds && !naive_holds ? 0 : 1;
}
