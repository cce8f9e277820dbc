// safety_qp.hpp: the exact box + half-plane QP  min ‖v − v_ref‖² s.t. aᵀv ≤ b, lo ≤ v ≤ hi  (N = 2 and N = 4)
// against a general NLP solver (NLopt SLSQP), its KKT conditions, and the least-violation answer when the box
// misses the half-plane (against the 2^N box corners).
#include "relsafe/core/safety_qp.hpp"
#include "relsafe/core/safety_filter.hpp"

#include <gtest/gtest.h>
#include <nlopt.hpp>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "relsafe/testing/checkers.hpp"
#include "relsafe/testing/generators.hpp"

namespace {
using namespace relsafe;
using relsafe::testing::min_over_box_corners;
using relsafe::testing::minimizes_over_box;
using relsafe::testing::satisfies_kkt;
namespace gen = relsafe::testing;

template <int N>
using VecN = Eigen::Matrix<double, N, 1>;

template <int N>
struct BoxQpInstance {
  VecN<N> v_ref, a, lo, hi;
  double b = 0.0;
};

template <int N>
void showValue(const BoxQpInstance<N>& q, std::ostream& os) {
  os << "v_ref = " << q.v_ref.transpose() << "; a = " << q.a.transpose() << "; b = " << q.b
     << "; lo = " << q.lo.transpose() << "; hi = " << q.hi.transpose();
}

// Random instance: lo < hi, v_ref often outside the box, a with zero components (probability 1/4 each), b of either
// sign, so that a fair share of instances is infeasible.
template <int N>
BoxQpInstance<N> random_box_qp() {
  BoxQpInstance<N> q;
  for (int i = 0; i < N; ++i) {
    q.lo(i) = *gen::real_in(-2.0, 1.0);
    q.hi(i) = q.lo(i) + *gen::real_in(0.01, 2.0);
    q.v_ref(i) = *gen::symmetric_real(4.0);
    q.a(i) = *gen::uniform_index(4) == 0 ? 0.0 : *gen::symmetric_real(2.0);
  }
  q.b = *gen::symmetric_real(3.0);
  return q;
}

// Oracle: NLopt's SLSQP on the same problem, started from the clipped reference.
template <int N>
struct NloptData {
  const BoxQpInstance<N>* q;
};
template <int N>
double objective(unsigned n, const double* x, double* grad, void* data) {
  const auto* q = static_cast<NloptData<N>*>(data)->q;
  double f = 0.0;
  for (unsigned i = 0; i < n; ++i) {
    const double d = x[i] - q->v_ref(static_cast<int>(i));
    f += d * d;
    if (grad) grad[i] = 2.0 * d;
  }
  return f;
}
template <int N>
double constraint(unsigned n, const double* x, double* grad, void* data) {
  const auto* q = static_cast<NloptData<N>*>(data)->q;
  double g = -q->b;
  for (unsigned i = 0; i < n; ++i) {
    g += q->a(static_cast<int>(i)) * x[i];
    if (grad) grad[i] = q->a(static_cast<int>(i));
  }
  return g;
}
template <int N>
VecN<N> nlopt_box_qp(const BoxQpInstance<N>& q) {
  NloptData<N> data{&q};
  nlopt::opt opt(nlopt::LD_SLSQP, N);
  std::vector<double> lo(q.lo.data(), q.lo.data() + N), hi(q.hi.data(), q.hi.data() + N);
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_min_objective(&objective<N>, &data);
  opt.add_inequality_constraint(&constraint<N>, &data, 1e-13);
  opt.set_xtol_abs(1e-13);
  opt.set_ftol_abs(1e-16);
  opt.set_maxeval(2000);
  const VecN<N> x0v = q.v_ref.cwiseMax(q.lo).cwiseMin(q.hi);
  std::vector<double> x(x0v.data(), x0v.data() + N);
  // SLSQP sometimes stops early with "roundoff-limited" (seen on thin boxes); restarting from its last iterate
  // converges. Restart until a run ends normally and no longer improves the objective.
  double f = 0.0, f_prev = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < 6; ++attempt) {
    bool normal = true;
    try {
      opt.optimize(x, f);
    } catch (const nlopt::roundoff_limited&) {
      normal = false;  // x holds the last iterate
      f = objective<N>(N, x.data(), nullptr, &data);
    }
    if (normal && f >= f_prev - 1e-15) break;
    f_prev = f;
  }
  return Eigen::Map<const VecN<N>>(x.data());
}

template <int N>
void check_against_oracle(const BoxQpInstance<N>& q) {
  {
    std::ostringstream os;
    os.precision(17);
    showValue(q, os);
    RC_LOG() << os.str() << "\n";
  }
  const QpResult<N> r = solve_box_halfplane_qp<N>(q.v_ref, q.a, q.b, q.lo, q.hi);
  RC_ASSERT(r.v.allFinite());
  RC_ASSERT(std::isfinite(r.lambda) && std::isfinite(r.violation));
  RC_ASSERT(std::abs(r.violation - (q.a.dot(r.v) - q.b)) < 1e-12);
  const double best_corner = min_over_box_corners<N>(q.a, q.lo, q.hi);
  const bool oracle_feasible = best_corner <= q.b;
  RC_TAG(oracle_feasible ? "feasible" : "infeasible");
  RC_ASSERT(r.feasible == oracle_feasible);
  if (r.feasible) {
    RELSAFE_RC_CHECK(satisfies_kkt<N>(q.v_ref, q.a, q.b, q.lo, q.hi, r.v, r.lambda, 1e-9));
    RC_ASSERT(r.constraint_active == (q.a.dot(q.v_ref.cwiseMax(q.lo).cwiseMin(q.hi)) > q.b));
    // The general solver reaches the same optimum (the problem is strictly convex, the optimum is unique).
    // Skip NLopt on near-degenerate feasible sets (a sliver of the box), where SLSQP's own accuracy is the issue.
    const double width = q.b - best_corner;
    if (width > 1e-3 && q.a.cwiseAbs().maxCoeff() > 0.0) {
      const VecN<N> v_nl = nlopt_box_qp<N>(q);
      RC_LOG() << "exact " << r.v.transpose() << " nlopt " << v_nl.transpose();
      // f(v) = ‖v − v_ref‖² is strongly convex with modulus 2 and ∇f(v*) = −2λa − (box terms) at the optimum v*
      // (v* = v_ref − λa inside the box), so for every v in the box f(v) − f(v*) ≥ ‖v − v*‖² − 2λ (a·v − b)⁺.
      // Applied to NLopt's point (in the box; a·v ≤ b up to its 1e-13 tolerance): the exact solution may be no
      // farther from it than NLopt's own suboptimality allows — whatever SLSQP's accuracy (it can stop 1e-5 short
      // on thin boxes) — and the check fails when NLopt finds a better point, or one more than ~7e-7 from ours.
      const double f_exact = (r.v - q.v_ref).squaredNorm(), f_nl = (v_nl - q.v_ref).squaredNorm();
      const double nl_excess = std::max(0.0, q.a.dot(v_nl) - q.b);
      RC_ASSERT((r.v - v_nl).squaredNorm() <= f_nl - f_exact + 2.0 * r.lambda * nl_excess + 1e-12);
    }
  } else {
    RC_ASSERT(r.violation > 0.0);
    RC_ASSERT(r.lambda == 0.0);
    RELSAFE_RC_CHECK(minimizes_over_box<N>(q.a, q.lo, q.hi, r.v, 1e-12));
    RC_ASSERT(std::abs(r.violation - (best_corner - q.b)) < 1e-12);
    // among the least-violating inputs, the closest to v_ref: free coordinates (a_i = 0) keep the clipped reference
    for (int i = 0; i < N; ++i)
      if (q.a(i) == 0.0) RC_ASSERT(r.v(i) == std::clamp(q.v_ref(i), q.lo(i), q.hi(i)));
  }
}

RC_GTEST_PROP(SafetyQp, MatchesNloptAndKktTwoVariables, ()) { check_against_oracle<2>(random_box_qp<2>()); }

RC_GTEST_PROP(SafetyQp, MatchesNloptAndKktFourVariables, ()) { check_against_oracle<4>(random_box_qp<4>()); }

// Instances built to be feasible with an active constraint (the projection onto the line, clamped to the box).
RC_GTEST_PROP(SafetyQp, ActiveConstraintFeasibleInstances, ()) {
  BoxQpInstance<2> q = random_box_qp<2>();
  const VecN<2> v0 = q.v_ref.cwiseMax(q.lo).cwiseMin(q.hi);
  const double lo_val = min_over_box_corners<2>(q.a, q.lo, q.hi), v0_val = q.a.dot(v0);
  RC_PRE(v0_val > lo_val);
  q.b = lo_val + *gen::real_in(0.0, 1.0) * (v0_val - lo_val);  // between the best corner and the reference
  const QpResult<2> r = solve_box_halfplane_qp<2>(q.v_ref, q.a, q.b, q.lo, q.hi);
  RC_ASSERT(r.feasible);
  RC_ASSERT(r.constraint_active);
  RC_ASSERT(r.lambda >= 0.0);
  RELSAFE_RC_CHECK(satisfies_kkt<2>(q.v_ref, q.a, q.b, q.lo, q.hi, r.v, r.lambda, 1e-9));
  RC_ASSERT(std::abs(r.violation) < 1e-9);  // active: on the line
  check_against_oracle<2>(q);
}

// The QP's feasibility test is the core's one definition of feasibility, φ = b − min_{U_ad} aᵀv ≥ 0
// (halfplane_feasibility_margin, which certify proves over the domain): they agree on every instance, and the
// least violation of an infeasible QP is −φ, also on instances placed exactly on the boundary φ = 0.
RC_GTEST_PROP(SafetyQp, FeasibilityIsTheMarginOfTheCoreDefinition, ()) {
  BoxQpInstance<2> q = random_box_qp<2>();
  const VelocityBox box{q.lo, q.hi};
  if (*gen::uniform_index(4) == 0) q.b = -halfplane_feasibility_margin(HalfPlane<double>{q.a, 0.0}, box);  // φ = 0
  const HalfPlane<double> hq{q.a, q.b};
  const double phi = halfplane_feasibility_margin(hq, box);
  const QpResult<2> r = solve_box_halfplane_qp<2>(q.v_ref, q.a, q.b, q.lo, q.hi);
  RC_TAG(phi == 0.0 ? "on the boundary" : (phi > 0.0 ? "feasible" : "infeasible"));
  RC_ASSERT(r.feasible == (phi >= 0.0));
  if (!r.feasible) RC_ASSERT(r.violation == -phi);
}

// --------------------------------------------------------------------------- named cases -------------------------

TEST(SafetyQp, FeasibleReferenceIsReturnedUnchanged) {
  const Eigen::Vector2d v_ref(0.2, -0.1), a(1.0, 1.0), lo(-0.5, -0.5), hi(0.5, 0.5);
  const QpResult<2> r = solve_box_halfplane_qp<2>(v_ref, a, 0.5, lo, hi);
  EXPECT_TRUE(r.feasible);
  EXPECT_FALSE(r.constraint_active);
  EXPECT_EQ(r.v, v_ref);
  EXPECT_EQ(r.lambda, 0.0);
  EXPECT_DOUBLE_EQ(r.violation, 0.1 - 0.5);
}

TEST(SafetyQp, ReferenceOutsideTheBoxIsClippedWhenThatIsFeasible) {
  const Eigen::Vector2d v_ref(2.0, -3.0), a(0.0, 1.0), lo(-0.5, -0.5), hi(0.5, 0.5);
  const QpResult<2> r = solve_box_halfplane_qp<2>(v_ref, a, 0.0, lo, hi);
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.v, Eigen::Vector2d(0.5, -0.5));
  EXPECT_EQ(r.lambda, 0.0);
}

TEST(SafetyQp, ProjectionOntoTheLineInsideTheBox) {
  // v_ref = (1, 1), a = (1, 1), b = 0, big box: the projection onto x + y = 0 is (0, 0) with λ = 1 (v = v_ref − λa).
  const Eigen::Vector2d v_ref(1.0, 1.0), a(1.0, 1.0), lo(-5, -5), hi(5, 5);
  const QpResult<2> r = solve_box_halfplane_qp<2>(v_ref, a, 0.0, lo, hi);
  EXPECT_TRUE(r.feasible);
  EXPECT_TRUE(r.constraint_active);
  EXPECT_NEAR(r.v(0), 0.0, 1e-15);
  EXPECT_NEAR(r.v(1), 0.0, 1e-15);
  EXPECT_NEAR(r.lambda, 1.0, 1e-15);
}

TEST(SafetyQp, NormalsTooSmallToSquareGiveNoNaN) {
  // The instance above with a scaled by 1e-170: ‖a‖² underflows to 0, so the closed form would divide by zero;
  // the walk answers, with finite numbers and a violation at the scale of a.
  const Eigen::Vector2d v_ref(1.0, 1.0), lo(-5, -5), hi(5, 5);
  for (const double scale : {1e-150, 1e-160, 1e-170, 1e-300}) {
    const Eigen::Vector2d a = scale * Eigen::Vector2d(1.0, 1.0);
    const QpResult<2> r = solve_box_halfplane_qp<2>(v_ref, a, 0.0, lo, hi);
    SCOPED_TRACE(scale);
    EXPECT_TRUE(r.v.allFinite());
    EXPECT_TRUE(std::isfinite(r.lambda));
    EXPECT_TRUE(r.feasible);
    EXPECT_LE(r.violation, 10 * scale);
  }
}

TEST(SafetyQp, ProjectionThatHitsABoxFace) {
  // v_ref = (0.4, 0), a = (1, 2), b = −0.6, box [−0.5, 0.5]²: the unconstrained projection is (0.2, −0.4) (λ = 0.2),
  // inside the box. Shrink the box in y to [−0.3, 0.5]: then y sticks at −0.3 and x + 2(−0.3) = −0.6 gives x = 0,
  // with λ = 0.4 (x = 0.4 − λ).
  const Eigen::Vector2d v_ref(0.4, 0.0), a(1.0, 2.0);
  const QpResult<2> r1 =
      solve_box_halfplane_qp<2>(v_ref, a, -0.6, Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(0.5, 0.5));
  EXPECT_TRUE(r1.feasible);
  EXPECT_NEAR(r1.v(0), 0.2, 1e-15);
  EXPECT_NEAR(r1.v(1), -0.4, 1e-15);
  EXPECT_NEAR(r1.lambda, 0.2, 1e-15);
  const QpResult<2> r2 =
      solve_box_halfplane_qp<2>(v_ref, a, -0.6, Eigen::Vector2d(-0.5, -0.3), Eigen::Vector2d(0.5, 0.5));
  EXPECT_TRUE(r2.feasible);
  EXPECT_NEAR(r2.v(0), 0.0, 1e-15);
  EXPECT_NEAR(r2.v(1), -0.3, 1e-15);
  EXPECT_NEAR(r2.lambda, 0.4, 1e-15);
}

TEST(SafetyQp, ZeroNormalWithNonnegativeBoundAdmitsEverything) {
  const Eigen::Vector2d v_ref(3.0, -0.2), a(0.0, 0.0), lo(-1, -1), hi(1, 1);
  for (const double b : {0.0, 2.0}) {
    const QpResult<2> r = solve_box_halfplane_qp<2>(v_ref, a, b, lo, hi);
    EXPECT_TRUE(r.feasible) << b;
    EXPECT_FALSE(r.constraint_active);
    EXPECT_EQ(r.v, Eigen::Vector2d(1.0, -0.2));
    EXPECT_EQ(r.lambda, 0.0);
  }
}

TEST(SafetyQp, ZeroNormalWithNegativeBoundIsInfeasible) {
  const Eigen::Vector2d v_ref(3.0, -0.2), a(0.0, 0.0), lo(-1, -1), hi(1, 1);
  const QpResult<2> r = solve_box_halfplane_qp<2>(v_ref, a, -0.25, lo, hi);
  EXPECT_FALSE(r.feasible);
  EXPECT_DOUBLE_EQ(r.violation, 0.25);
  EXPECT_EQ(r.v, Eigen::Vector2d(1.0, -0.2));  // every input violates equally: keep the clipped reference
  EXPECT_TRUE(r.v.allFinite());
}

TEST(SafetyQp, ConstraintTouchingTheBoxAtOneCorner) {
  // x + y ≤ −1 over [−0.5, 0.5]²: the only feasible point is the corner (−0.5, −0.5).
  const Eigen::Vector2d a(1.0, 1.0), lo(-0.5, -0.5), hi(0.5, 0.5);
  for (const Eigen::Vector2d& v_ref :
       {Eigen::Vector2d(0.3, 0.1), Eigen::Vector2d(5, 5), Eigen::Vector2d(-3, 0.4), Eigen::Vector2d(-0.5, -0.5)}) {
    const QpResult<2> r = solve_box_halfplane_qp<2>(v_ref, a, -1.0, lo, hi);
    EXPECT_TRUE(r.feasible) << v_ref.transpose();
    EXPECT_NEAR(r.v(0), -0.5, 1e-15) << v_ref.transpose();
    EXPECT_NEAR(r.v(1), -0.5, 1e-15) << v_ref.transpose();
    EXPECT_LE(r.violation, 1e-15);
  }
  // an epsilon further and the box misses the half-plane: infeasible, the corner is the least violating input
  const QpResult<2> r = solve_box_halfplane_qp<2>(Eigen::Vector2d(0.3, 0.1), a, -1.0 - 1e-9, lo, hi);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.v, Eigen::Vector2d(-0.5, -0.5));
  EXPECT_NEAR(r.violation, 1e-9, 1e-15);
}

TEST(SafetyQp, InfeasibleMinimizesTheConstraintOverTheBox) {
  // a = (1, −2), b = −3 over [−0.5, 0.5]²: best corner (−0.5, 0.5) gives −1.5 > −3.
  const Eigen::Vector2d a(1.0, -2.0), lo(-0.5, -0.5), hi(0.5, 0.5);
  const QpResult<2> r = solve_box_halfplane_qp<2>(Eigen::Vector2d(0.1, 0.1), a, -3.0, lo, hi);
  EXPECT_FALSE(r.feasible);
  EXPECT_FALSE(r.constraint_active);
  EXPECT_EQ(r.v, Eigen::Vector2d(-0.5, 0.5));
  EXPECT_DOUBLE_EQ(r.violation, 1.5);
}

TEST(SafetyQp, FourVariablesCentralizedShape) {
  // [p12; p21]ᵀ [v1; v2] ≤ b with p12 = (2, 0), p21 = (2, 0), b = 0, v_ref = (0.5, 0, 0.5, 0) in [−1, 1]^4:
  // by symmetry v1x = v2x = 0.5 − 2λ with 2·(2(0.5 − 2λ)) = 0 ⇒ λ = 1/4, v = 0.
  Eigen::Vector4d v_ref(0.5, 0, 0.5, 0), a(2, 0, 2, 0), lo = -Eigen::Vector4d::Ones(), hi = Eigen::Vector4d::Ones();
  const QpResult<4> r = solve_box_halfplane_qp<4>(v_ref, a, 0.0, lo, hi);
  EXPECT_TRUE(r.feasible);
  EXPECT_NEAR(r.lambda, 0.25, 1e-15);
  EXPECT_LT(r.v.cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
