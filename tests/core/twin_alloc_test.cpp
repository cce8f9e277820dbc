// No heap allocation in a twin-aware EKF step, a multi-hypothesis or a multi-neighbour filter call: global operator new
// is counted around the calls (this executable only).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "relsafe/core/safety_filter.hpp"
#include "relsafe/core/twin_ekf.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// The replacement operator new takes its memory from malloc, so free is the matching release; g++ cannot see
// the pairing through the replacement at -O1 and warns (-Wmismatched-new-delete).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace relsafe {
namespace {

TEST(TwinAllocation, StepAndFilterDoNotAllocate) {
  TagLayout l;
  l.self.resize(2, 2);
  l.other.resize(2, 2);
  l.self << 0.2, -0.2, 0.0, 0.0;
  l.other << 0.2, -0.2, 0.0, 0.0;
  TwinEkf bank(l, EkfConfig{}, TwinEkfConfig{}, RelState(0.1, -3.0, 3.0), 0.1 * Mat3::Identity());
  FilterConfig fc;
  fc.family = Family::thm6;
  fc.params = ConditionParams<double>{0.5, 0.5, 0.5, 0.3, 0.7072, 0.5, 0.1, 0.0, 16.0, 0.125, 0.02};
  RangeVector d = ranges(RelState(0.0, -3.0, 3.14), l);
  const Twist2 u1{Vec2(0.0, -0.2), 0.01}, u2{Vec2(0.0, -0.2), 0.0};
  const long before = g_allocations.load();
  double sink = 0.0;
  for (int k = 0; k < 50; ++k) {
    bank.predict(u1, u2, 0.25);
    bank.update(d);
    std::array<HypothesisEstimate, 2> hs{};
    for (int h = 0; h < bank.hypothesis_count(); ++h)
      hs[static_cast<std::size_t>(h)] = {bank.hypothesis(h).state().head<2>(), bank.hypothesis(h).position_covariance(),
                                         bank.weight(h)};
    const HypothesesFilterOutput out =
        filter_velocity_hypotheses(fc, Vec2(0.0, -0.3), std::span<const HypothesisEstimate>(hs.data(), 2), 1.0, 0.0);
    sink += out.v.x();
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(TwinAllocation, MultiNeighbourFilterDoesNotAllocate) {
  FilterConfig fc;
  fc.family = Family::prop2;  // infeasible for the nearest neighbours: the fallback runs too
  fc.params = ConditionParams<double>{0.5, 0.5, 0.5, 0.3, 0.7072, 0.5, 0.1, 0.0, 16.0, 0.125, 0.02};
  std::array<NeighbourEstimate, 12> nb{};
  for (std::size_t j = 0; j < nb.size(); ++j) {
    const double th = 0.5 * static_cast<double>(j), r = 1.05 + 0.1 * static_cast<double>(j);
    nb[j] = {r * Vec2(std::cos(th), std::sin(th)), 0.01 * Mat2::Identity(), 0.5, r};
  }
  std::array<HalfPlane<double>, 12> hp;
  const long before = g_allocations.load();
  double sink = 0.0;
  for (int k = 0; k < 50; ++k) {
    const NeighbourFilterOutput out = filter_velocity_neighbours(fc, Vec2(0.01 * k, -0.3), nb, hp);
    sink += out.v.x() + out.least_violation;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

// The same for the options: exact prediction, continuous noise, sequential and joint updates with a
// common-mode term, per-row variances, an affine bias and gating, on 8 + 8 tags (64 ranges).
TEST(EkfAllocation, EveryOptionOnSixtyFourRangesDoesNotAllocate) {
  TagMatrix t(2, 8);
  for (int i = 0; i < 8; ++i) t.col(i) = 0.2 * Vec2(std::cos(0.785398 * i), std::sin(0.785398 * i));
  const TagLayout l{t, t};
  EkfConfig cfg = EkfConfig::continuous_time({{{1e-3, 1e-3}, {1e-3, 1e-3}}});
  cfg.common_mode_variance = 0.004;
  cfg.bias = RangeBias::affine(RangeVector::Constant(64, -0.2), RangeVector::Constant(64, 0.03));
  EkfConfig joint = cfg;
  joint.update = EkfUpdate::joint;
  RelativeEkf a(l, cfg, RelState(0.1, -3.0, 3.0), 0.1 * Mat3::Identity());
  RelativeEkf b(l, joint, RelState(0.1, -3.0, 3.0), 0.1 * Mat3::Identity());
  const RangeVector d = ranges(RelState(0.0, -3.0, 3.14), l);
  const RangeVector row = RangeVector::Constant(64, 0.01);
  const Twist2 u1{Vec2(0.0, -0.2), 0.4}, u2{Vec2(0.0, -0.2), 0.0};
  const long before = g_allocations.load();
  for (int k = 0; k < 20; ++k)
    for (RelativeEkf* e : {&a, &b}) {
      e->predict(u1, u2, 1.0);
      RangeMask valid = RangeMask::Constant(64, true);
      e->gate(d, valid, 5.0, row);
      e->update(d, valid, row);
      e->update(d);
    }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(a.state().allFinite() && b.state().allFinite());
}

}  // namespace
}  // namespace relsafe
