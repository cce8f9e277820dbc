// No heap allocation in a twin-aware EKF step, a multi-hypothesis or a multi-neighbour filter call: global operator new
// is counted around the calls (this executable only).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "relsafe/core/safety_filter.hpp"
#include "relsafe/core/twin_ekf.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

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
    const HypothesesFilterOutput out = filter_velocity_hypotheses(
        fc, Vec2(0.0, -0.3), std::span<const HypothesisEstimate>(hs.data(), 2), 1.0, 0.0);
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

}  // namespace
}  // namespace relsafe
