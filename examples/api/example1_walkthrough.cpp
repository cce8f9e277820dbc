// Walkthrough of thesis §4.1 Example 1 and the follow-up after Proposition 2, with the library API.
//
// Two robots travel toward each other (ψ12 = π). R = 1/2, α(h) = 2h, w1 = w2 = 1/2. Each robot
// believes the other is at p̂ = [2, 0] while it really is at p = [1, 0], on the collision boundary.
// Corollary 1 evaluated at the estimate admits v = [1, 0] (moving toward the other robot); at the
// truth it admits no input with a positive first component. Propositions 1 and 2, which budget for
// an error ‖e‖ ≤ γ = 1 with speeds ‖v‖ ≤ k_b = 1, push the robots apart instead.
//
// Build: part of the default build (target example1_walkthrough); run build/<preset>/examples/example1_walkthrough
#include <cstdio>

#include "relsafe/core/conditions.hpp"

using relsafe::ConditionParams;
using relsafe::HalfPlane;
using relsafe::Vec2;

namespace {
void show(const char* what, const HalfPlane<double>& hp, const Vec2& v) {
  std::printf("  %-34s a = [%g, %g], b = %g : a^T v = %g -> %s\n", what, hp.a.x(), hp.a.y(), hp.b, hp.a.dot(v),
              hp.slack(v) >= 0 ? "admitted" : "rejected");
}
}  // namespace

int main() {
  ConditionParams<double> c{};
  c.R = 0.5;
  c.alpha = 2.0;  // α(h) = 2h
  c.w = 0.5;
  c.gamma = 1.0;
  c.kb = 1.0;

  const Vec2 p_hat(2.0, 0.0), p_true(1.0, 0.0), v(1.0, 0.0);
  std::printf("Example 1 (§4.1): estimate p_hat = [2, 0], truth p = [1, 0], input v = [1, 0]\n");
  std::printf("  h(p) = %g (on the boundary of C), h(p_hat) = %g\n", relsafe::barrier_h(p_true, c.R),
              relsafe::barrier_h(p_hat, c.R));
  show("Corollary 1 (4.5) at the estimate", relsafe::cor1_halfplane(p_hat, c), v);
  show("Corollary 1 (4.5) at the truth", relsafe::cor1_halfplane(p_true, c), v);
  show("Proposition 1 at the estimate", relsafe::prop1_halfplane(p_hat, c), v);
  show("Proposition 2 at the estimate", relsafe::prop2_halfplane(p_hat, c), v);
  std::printf("  -> Prop 1 and Prop 2 both require v_x <= -1/2: the robots are pushed apart.\n\n");

  c.kb = 2.0;
  const Vec2 p_far(3.0, 0.0);
  std::printf("Follow-up after Proposition 2: p_hat = [3, 0], k_b = 2, gamma = 1\n");
  show("Proposition 1", relsafe::prop1_halfplane(p_far, c), Vec2(1.0 / 3.0, 0.0));
  show("Proposition 2", relsafe::prop2_halfplane(p_far, c), Vec2(1.0 / 3.0, 0.0));
  std::printf("  -> Prop 1: [3 0] v <= 1, Prop 2: [3 0] v <= 3 — Prop 2 leaves more room to reach the goal.\n");
  return 0;
}
