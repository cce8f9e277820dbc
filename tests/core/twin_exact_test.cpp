// The mirror twin reproduces the ranges EXACTLY: core's templated twin formulas (mirror_twin.hpp)
// instantiated in CGAL's exact rationals, with rational rotations c = (1 − t²)/(1 + t²), s = 2t/(1 + t²)
// (every rational point of the unit circle but (−1, 0) is of this form), for random rational layouts and
// poses. No tolerance anywhere: == on exact numbers.
#include <CGAL/Exact_rational.h>
#include <gtest/gtest.h>

#include "relsafe/core/mirror_twin.hpp"
#include "relsafe/core/random.hpp"

namespace relsafe {
namespace {

using Q = CGAL::Exact_rational;
using V = Vec2T<Q>;
using M = Mat2T<Q>;

Q rational(Rng& rng, int max_num = 40, int max_den = 17) {
  const long num = static_cast<long>(rng.next_u64() % static_cast<std::uint64_t>(2 * max_num + 1)) - max_num;
  const long den = 1 + static_cast<long>(rng.next_u64() % static_cast<std::uint64_t>(max_den));
  return Q(num) / Q(den);
}
V point(Rng& rng) { return V(rational(rng), rational(rng)); }
V distinct_from(Rng& rng, const V& a) {
  for (;;) {
    V b = point(rng);
    if (b != a) return b;
  }
}
/// Rotation by the rational point of the circle with parameter t (angle 2 atan t).
M rational_rotation(const Q& t) {
  const Q d = Q(1) + t * t;
  const Q c = (Q(1) - t * t) / d, s = Q(2) * t / d;
  M R;
  R << c, Q(0) - s, s, c;
  return R;
}
RigidMotionT<Q> pose(Rng& rng) { return {point(rng), rational_rotation(rational(rng))}; }

bool is_rotation(const M& R) {
  const M I = R.transpose() * R;
  return I(0, 0) == Q(1) && I(1, 1) == Q(1) && I(0, 1) == Q(0) && I(1, 0) == Q(0) &&
         R(0, 0) * R(1, 1) - R(0, 1) * R(1, 0) == Q(1);
}
bool same_motion(const RigidMotionT<Q>& a, const RigidMotionT<Q>& b) { return a.p == b.p && a.R == b.R; }

constexpr int kTrials = 400;

TEST(MirrorTwinExact, TwoTagsEachTwinReproducesAllFourRangesExactly) {
  Rng rng(20240611);
  for (int trial = 0; trial < kTrials; ++trial) {
    const V r1 = point(rng), r2 = distinct_from(rng, r1);  // own tags
    const V r3 = point(rng), r4 = distinct_from(rng, r3);  // other robot's tags
    const MirrorLineT<Q> L1{r1, V(r2 - r1)}, L2{r3, V(r4 - r3)};
    const RigidMotionT<Q> x = pose(rng);
    const RigidMotionT<Q> tw = mirror_twin_motion(x, L1, L2);
    ASSERT_TRUE(is_rotation(tw.R)) << "trial " << trial;
    for (const V& rn : {r1, r2})
      for (const V& rm : {r3, r4}) ASSERT_EQ(squared_tag_range(tw, rn, rm), squared_tag_range(x, rn, rm));
    // The construction from robot 2's side is the same motion, and the twin of the twin is the pose.
    ASSERT_TRUE(same_motion(mirror_twin_motion_from_other_side(x, L1, L2), tw)) << "trial " << trial;
    ASSERT_TRUE(same_motion(mirror_twin_motion(tw, L1, L2), x)) << "trial " << trial;
  }
}

TEST(MirrorTwinExact, CollinearExtraTagsStillReproduceTheRanges) {
  Rng rng(7);
  for (int trial = 0; trial < kTrials; ++trial) {
    const V r1 = point(rng), r2 = distinct_from(rng, r1);
    const V r3 = point(rng), r4 = distinct_from(rng, r3);
    // Third tags on the same lines (rational affine combinations).
    const Q a = rational(rng), b = rational(rng);
    const V r1b = r1 + a * V(r2 - r1), r3b = r3 + b * V(r4 - r3);
    const MirrorLineT<Q> L1{r1, V(r2 - r1)}, L2{r3, V(r4 - r3)};
    const RigidMotionT<Q> x = pose(rng);
    const RigidMotionT<Q> tw = mirror_twin_motion(x, L1, L2);
    for (const V& rn : {r1, r2, r1b})
      for (const V& rm : {r3, r4, r3b}) ASSERT_EQ(squared_tag_range(tw, rn, rm), squared_tag_range(x, rn, rm));
  }
}

// With a third tag off the line, the reflection no longer preserves ranges: the same construction
// changes some range (exactly decided), so a layout with non-collinear tags has no twin from that side.
TEST(MirrorTwinExact, NonCollinearThirdTagBreaksTheTwin) {
  Rng rng(99);
  int broken_self = 0, broken_other = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const V r1 = point(rng), r2 = distinct_from(rng, r1);
    const V r3 = point(rng), r4 = distinct_from(rng, r3);
    const MirrorLineT<Q> L1{r1, V(r2 - r1)}, L2{r3, V(r4 - r3)};
    V off1 = point(rng), off2 = point(rng);
    auto off_line = [](const V& p, const MirrorLineT<Q>& L) {
      const V w = p - L.a;
      return L.u(0) * w(1) - L.u(1) * w(0) != Q(0);
    };
    if (!off_line(off1, L1) || !off_line(off2, L2)) continue;
    const RigidMotionT<Q> x = pose(rng);
    const RigidMotionT<Q> tw = mirror_twin_motion(x, L1, L2);
    // Own third tag off L1: the twin changes a range from it unless the other tag happens to lie on L1
    // after the move (a measure-zero coincidence we count, not assume).
    bool changed_self = false, changed_other = false;
    for (const V& rm : {r3, r4}) changed_self |= squared_tag_range(tw, off1, rm) != squared_tag_range(x, off1, rm);
    for (const V& rn : {r1, r2}) changed_other |= squared_tag_range(tw, rn, off2) != squared_tag_range(x, rn, off2);
    broken_self += changed_self ? 1 : 0;
    broken_other += changed_other ? 1 : 0;
  }
  EXPECT_GT(broken_self, kTrials / 2);
  EXPECT_GT(broken_other, kTrials / 2);
}

// Core's double implementation (angles, atan2, wrap) agrees with the exact twin at the same inputs.
TEST(MirrorTwinExact, DoubleTwinMatchesExactTwin) {
  Rng rng(3);
  double worst = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const V r1 = point(rng), r2 = distinct_from(rng, r1);
    const V r3 = point(rng), r4 = distinct_from(rng, r3);
    const Q t = rational(rng);
    const RigidMotionT<Q> x{point(rng), rational_rotation(t)};
    const RigidMotionT<Q> tw = mirror_twin_motion(x, MirrorLineT<Q>{r1, V(r2 - r1)}, MirrorLineT<Q>{r3, V(r4 - r3)});
    auto d = [](const Q& q) { return CGAL::to_double(q); };
    TagLayout layout;
    layout.self.resize(2, 2);
    layout.other.resize(2, 2);
    layout.self << d(r1(0)), d(r2(0)), d(r1(1)), d(r2(1));
    layout.other << d(r3(0)), d(r4(0)), d(r3(1)), d(r4(1));
    const RelState xd(d(x.p(0)), d(x.p(1)), std::atan2(d(x.R(1, 0)), d(x.R(0, 0))));
    const auto twd = mirror_twin(xd, layout);
    ASSERT_TRUE(twd.has_value());
    const double scale = 1.0 + xd.head<2>().norm();
    worst = std::max(worst, std::abs((*twd)(0) - d(tw.p(0))) / scale);
    worst = std::max(worst, std::abs((*twd)(1) - d(tw.p(1))) / scale);
    worst = std::max(worst, std::abs(wrap_angle((*twd)(2) - std::atan2(d(tw.R(1, 0)), d(tw.R(0, 0))))));
  }
  EXPECT_LT(worst, 1e-12);
}

}  // namespace
}  // namespace relsafe
