// The test-support headers themselves (tests/support/relsafe/testing): every generator honours its documented
// contract, and every checker accepts what it should and rejects what it should (so a passing property built on
// them means something).
#include "relsafe/testing/generators.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <numbers>

#include "relsafe/testing/checkers.hpp"

namespace {
using namespace relsafe;
namespace gen = relsafe::testing;
using namespace relsafe::testing;
using relsafe::testing::kPi;

RC_GTEST_PROP(Generators, RealInIsHalfOpen, ()) {
  const double lo = *gen::symmetric_real(10.0);
  const double hi = lo + *gen::real_in(1e-3, 10.0);
  const double x = *gen::real_in(lo, hi);
  RC_ASSERT(x >= lo);
  RC_ASSERT(x < hi);
}

RC_GTEST_PROP(Generators, SymmetricRealAndHeadingRanges, ()) {
  const double s = *gen::real_in(1e-3, 10.0);
  const double x = *gen::symmetric_real(s);
  RC_ASSERT(x > -s);
  RC_ASSERT(x <= s);
  const double psi = *gen::heading();
  RC_ASSERT(psi > -kPi);
  RC_ASSERT(psi <= kPi);
  const int k = *gen::uniform_index(7);
  RC_ASSERT(k >= 0);
  RC_ASSERT(k < 7);
}

TEST(Generators, HeadingCoversTheCircle) {
  // crude coverage: over many draws both halves and both ends of (−π, π] are visited
  double lo = kPi, hi = -kPi;
  const auto g = gen::heading();
  for (int i = 0; i < 2000; ++i) {
    const double psi = g(rc::Random(static_cast<std::uint64_t>(i)), 50).value();
    lo = std::min(lo, psi);
    hi = std::max(hi, psi);
  }
  EXPECT_LT(lo, -3.0);
  EXPECT_GT(hi, 3.0);
}

RC_GTEST_PROP(Generators, PositionsAndStates, ()) {
  const double r = *gen::real_in(0.1, 10.0);
  RC_ASSERT(gen::position_in_disk(r)(rc::Random(*rc::gen::arbitrary<std::uint64_t>()), 100).value().norm() <
            r * (1 + 1e-12));
  const Vec2 p = *gen::position_in_annulus(0.5 * r, r);
  RC_ASSERT(p.norm() >= 0.5 * r * (1 - 1e-12));
  RC_ASSERT(p.norm() < r * (1 + 1e-12));
  const RelState x = *gen::relative_state(r);
  RC_ASSERT(x.head<2>().norm() < r * (1 + 1e-12));
  RC_ASSERT(x(2) > -kPi && x(2) <= kPi);
  const Pose2 q = *gen::pose(r);
  RC_ASSERT(q.p.norm() < r * (1 + 1e-12));
  const Twist2 u = *gen::twist(0.5, 0.2);
  RC_ASSERT(u.v.cwiseAbs().maxCoeff() <= 0.5 && std::abs(u.omega) <= 0.2);
}

RC_GTEST_PROP(Generators, TagLayoutsAreDistinctAndNearTheBody, ()) {
  const TagLayout l = *gen::tag_layout_any_count();
  for (const TagMatrix* t : {&l.self, &l.other}) {
    RC_ASSERT(t->cols() >= 1 && t->cols() <= kMaxTags);
    RC_ASSERT(gen::min_tag_separation(*t) >= 0.02);
    for (Eigen::Index i = 0; i < t->cols(); ++i) RC_ASSERT(t->col(i).norm() < 0.5);
  }
  const TagLayout two = *gen::tag_layout();
  RC_ASSERT(two.self.cols() == 2 && two.other.cols() == 2);
  RC_ASSERT(two.num_ranges() == 4);
}

RC_GTEST_PROP(Generators, ConditionParamsArePositiveWithSharesInTheUnitInterval, ()) {
  const ConditionParams<double> c = *gen::condition_params();
  for (const double v : {c.R, c.alpha, c.gamma, c.kb, c.M, c.gamma_h, c.m1, c.m2}) RC_ASSERT(v > 0.0);
  RC_ASSERT(c.w > 0.0 && c.w < 1.0);
  RC_ASSERT(c.eta > 0.0 && c.eta < 1.0);
  RC_ASSERT(c.m1 * c.m1 <= c.m2 * (1 + 1e-15));
}

RC_GTEST_PROP(Generators, VelocityBoxesContainZeroAndSamplesStayInside, ()) {
  const VelocityBox b = *gen::velocity_box(2.0);
  RC_ASSERT((b.lo.array() < 0.0).all());
  RC_ASSERT((b.hi.array() > 0.0).all());
  RC_ASSERT(b.contains(Vec2::Zero()));
  const Vec2 v = *gen::velocity_in_box(b);
  RC_ASSERT(b.contains(v));
  RC_ASSERT(gen::velocity_in_ball(0.7)(rc::Random(*rc::gen::arbitrary<std::uint64_t>()), 100).value().norm() < 0.7);
}

TEST(Generators, ThesisLayout) {
  const TagLayout l = gen::thesis_tag_layout();
  EXPECT_EQ(l.self.col(0), Vec2(0.2, 0.0));
  EXPECT_EQ(l.self.col(1), Vec2(-0.2, 0.0));
  EXPECT_EQ(l.other, l.self);
}

// ------------------------------------------------------------------ checkers -------------------------------------

TEST(Checkers, SymmetricPsd) {
  Mat3 P = Mat3::Identity();
  EXPECT_TRUE(is_symmetric_psd(P, 1e-12));
  EXPECT_TRUE(is_symmetric_pd(P, 1e-12));
  P(2, 2) = 0.0;  // semidefinite, not definite
  EXPECT_TRUE(is_symmetric_psd(P, 1e-12));
  EXPECT_FALSE(is_symmetric_pd(P, 1e-12));
  P(2, 2) = -1e-3;  // indefinite
  EXPECT_FALSE(is_symmetric_psd(P, 1e-12));
  Mat3 A = Mat3::Identity();
  A(0, 1) = 1e-6;  // asymmetric
  EXPECT_FALSE(is_symmetric_psd(A, 1e-12));
  EXPECT_TRUE(is_symmetric_psd(A, 1e-5));
  Mat3 N = Mat3::Identity();
  N(1, 1) = std::nan("");
  EXPECT_FALSE(is_symmetric_psd(N, 1e-12));
  // positive diagonal does not make a matrix PSD
  Mat3 B;
  B << 1, 2, 0, 2, 1, 0, 0, 0, 1;
  EXPECT_FALSE(is_symmetric_psd(B, 1e-12));
}

TEST(Checkers, CentralDifferenceOfAKnownFunction) {
  // f(x, y) = (x² y, sin x) has Jacobian [2xy, x²; cos x, 0]
  const Vec2 x(0.7, -1.3);
  const Eigen::MatrixXd J =
      central_difference_jacobian([](const Vec2& z) { return Vec2(z(0) * z(0) * z(1), std::sin(z(0))); }, x, 1e-6);
  Mat2 expected;
  expected << 2 * 0.7 * -1.3, 0.49, std::cos(0.7), 0.0;
  EXPECT_TRUE(matrices_close(J, expected, 1e-8));
  expected(0, 0) += 1e-4;
  EXPECT_FALSE(matrices_close(J, expected, 1e-8));
}

TEST(Checkers, KktAcceptsTheOptimumAndRejectsOthers) {
  // min ‖v − (1, 1)‖² s.t. v_x + v_y ≤ 0 in [−5, 5]²: v* = (0, 0), λ = 1.
  const Eigen::Vector2d v_ref(1, 1), a(1, 1), lo(-5, -5), hi(5, 5);
  EXPECT_TRUE(satisfies_kkt<2>(v_ref, a, 0.0, lo, hi, Eigen::Vector2d(0, 0), 1.0, 1e-12));
  EXPECT_FALSE(satisfies_kkt<2>(v_ref, a, 0.0, lo, hi, Eigen::Vector2d(0, 0), 0.5, 1e-12));   // wrong multiplier
  EXPECT_FALSE(satisfies_kkt<2>(v_ref, a, 0.0, lo, hi, Eigen::Vector2d(-1, 1), 1.0, 1e-12));  // feasible, not optimal
  EXPECT_FALSE(satisfies_kkt<2>(v_ref, a, 0.0, lo, hi, Eigen::Vector2d(1, 1), 0.0, 1e-12));   // infeasible
  EXPECT_FALSE(satisfies_kkt<2>(v_ref, a, 0.0, lo, hi, Eigen::Vector2d(3, 3), -2.0, 1e-12));  // negative multiplier
  // slack constraint with a positive multiplier violates complementary slackness
  EXPECT_FALSE(satisfies_kkt<2>(Eigen::Vector2d(-1, -1), a, 10.0, lo, hi, Eigen::Vector2d(-2, -2), 1.0, 1e-12));
  // box-active optimum: v_ref outside the box, constraint inactive
  EXPECT_TRUE(satisfies_kkt<2>(Eigen::Vector2d(-9, 0), a, 0.0, lo, hi, Eigen::Vector2d(-5, 0), 0.0, 1e-12));
}

TEST(Checkers, BoxCornersAndMinimizer) {
  const Eigen::Vector2d a(1.0, -2.0), lo(-1, -1), hi(1, 2);
  EXPECT_EQ(min_over_box_corners<2>(a, lo, hi), -1.0 - 4.0);
  EXPECT_TRUE(minimizes_over_box<2>(a, lo, hi, Eigen::Vector2d(-1, 2), 1e-12));
  EXPECT_FALSE(minimizes_over_box<2>(a, lo, hi, Eigen::Vector2d(-1, 1.9), 1e-12));
  EXPECT_FALSE(minimizes_over_box<2>(a, lo, hi, Eigen::Vector2d(-1.1, 2), 1e-12));  // outside the box
  EXPECT_TRUE(near_rel(1.0 + 1e-13, 1.0, 1e-12));
  EXPECT_FALSE(near_rel(1.0 + 1e-9, 1.0, 1e-12));
}

}  // namespace
