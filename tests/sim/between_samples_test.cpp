// between_samples.hpp and the simulator's between-sample metrics (docs/simulate.md, "Between samples"): the
// closed-form minimum over a held step agrees with dense sampling of the exact motion when no robot
// turns and bounds it from below under constant twists; a run reports it beside the sampled minimum.
#include "relsafe/sim/between_samples.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <limits>

#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/testing/bundled.hpp"
#include "relsafe/testing/generators.hpp"

namespace relsafe {
namespace {

/// min over τ of the true distance, by dense sampling of integrate_pose (2001 points).
double densely_sampled_min(const Pose2& a, const Pose2& b, const Twist2& ua, const Twist2& ub, double dt) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 2000; ++k) {
    const double tau = dt * k / 2000.0;
    best = std::min(best, (integrate_pose(b, ub, tau).p - integrate_pose(a, ua, tau).p).norm());
  }
  return best;
}

RC_GTEST_PROP(BetweenSamples, ClosedFormIsTheMinimumWhenNoRobotTurns, ()) {
  const Pose2 a{*testing::position_in_disk(3.0), *testing::heading()};
  const Pose2 b{*testing::position_in_disk(3.0), *testing::heading()};
  const Twist2 ua{*testing::position_in_disk(2.0), 0.0}, ub{*testing::position_in_disk(2.0), 0.0};
  const double dt = *testing::real_in(0.01, 2.0);
  const double closed =
      held_step_min_distance(a.p, b.p, integrate_pose(a, ua, dt).p, integrate_pose(b, ub, dt).p, ua, ub, dt);
  const double dense = densely_sampled_min(a, b, ua, ub, dt);
  RC_ASSERT(closed <= dense + 1e-12);  // a minimum over the whole step, not over the samples
  // dense sampling misses the true minimum by at most the motion in half a sampling interval
  const double half_step = 0.5 * dt / 2000.0 * (ua.v.norm() + ub.v.norm());
  RC_ASSERT(dense - closed <= half_step + 1e-12);
}

RC_GTEST_PROP(BetweenSamples, ChordLessTheArcBoundsIsALowerBoundUnderConstantTwists, ()) {
  const Pose2 a{*testing::position_in_disk(3.0), *testing::heading()};
  const Pose2 b{*testing::position_in_disk(3.0), *testing::heading()};
  const Twist2 ua{*testing::position_in_disk(1.0), *testing::real_in(-2.0, 2.0)};
  const Twist2 ub{*testing::position_in_disk(1.0), *testing::real_in(-2.0, 2.0)};
  const double dt = *testing::real_in(0.01, 1.0);
  const double bound =
      held_step_min_distance(a.p, b.p, integrate_pose(a, ua, dt).p, integrate_pose(b, ub, dt).p, ua, ub, dt);
  RC_ASSERT(bound <= densely_sampled_min(a, b, ua, ub, dt) + 1e-12);
}

TEST(BetweenSamples, HeadOnPassBetweenSamplesIsSeenOnlyBetweenThem) {
  // Two robots cross through each other's position exactly between two samples: the samples see 1 m, the
  // held step sees 0.
  const Pose2 a{Vec2(-0.5, 0.0), 0.0}, b{Vec2(0.5, 0.0), 0.0};
  const Twist2 ua{Vec2(1.0, 0.0), 0.0}, ub{Vec2(-1.0, 0.0), 0.0};
  const double d =
      held_step_min_distance(a.p, b.p, integrate_pose(a, ua, 1.0).p, integrate_pose(b, ub, 1.0).p, ua, ub, 1.0);
  EXPECT_DOUBLE_EQ((integrate_pose(b, ub, 1.0).p - integrate_pose(a, ua, 1.0).p).norm(), 1.0);
  EXPECT_DOUBLE_EQ(d, 0.0);
}

TEST(BetweenSamples, RunReportsItBesideTheSampledMinimum) {
  // §4.4.2's Proposition 2 pair (one run)
  const auto all = load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"));
  const Scenario& sc =
      *std::find_if(all.begin(), all.end(), [](const Scenario& v) { return v.filter.family == Family::prop2; });
  const RunResult r = simulate_run(sc, 7, true);
  const RunSummary& s = r.summary;
  EXPECT_LE(s.min_distance_between_samples, s.min_distance);
  EXPECT_GT(s.min_distance_between_samples, s.min_distance - 0.25);  // within half a step of relative motion
  EXPECT_GE(s.collision_steps_between_samples, 0);
  // The bound over each step is at most its two sampled ends.
  for (std::size_t k = 0; k + 1 < r.steps.size(); ++k) {
    const double d0 = r.steps[k].rel_true[0].head<2>().norm(), d1 = r.steps[k + 1].rel_true[0].head<2>().norm();
    EXPECT_GE(std::min(d0, d1) + 1e-12, s.min_distance_between_samples);
  }
}

TEST(SampledDataFilter, TightensTheGainToTheLoopsPeriodAndIsValidated) {
  const auto all = load_scenario(testing::example_path("scenarios/s442_sampled_data.yaml"));
  ASSERT_EQ(all.size(), 2u);
  const Scenario& sd = all[0];
  const Scenario& plain = all[1];
  ASSERT_TRUE(sd.filter.sampled_data);
  ASSERT_FALSE(plain.filter.sampled_data);
  EXPECT_DOUBLE_EQ(sd.estimator.Ts, 1.5);
  // alpha = 0.5 > 1/(2 Ts) = 1/3: the sampled-data filter runs with 1/3, the plain one with 0.5
  EXPECT_DOUBLE_EQ(condition_params_at(sd, 0, 0.0).alpha, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(condition_params_at(plain, 0, 0.0).alpha, 0.5);
  EXPECT_DOUBLE_EQ(sampled_data_alpha(0.5, 0.25), 0.5);  // a fast loop keeps the gain
  const std::string bad = "params: " + testing::example_path("params/thesis-4.4.yaml") + R"(
robots:
  - {start: [0.0, 3.0, 0.0], goal: [0.0, -3.0, 0.0]}
  - {start: [0.0, -3.0, 0.0], goal: [0.0, 3.0, 0.0]}
filter: {family: prop2, sampled_data: 3}
)";
  try {
    (void)parse_scenario(bad, "bad.yaml");
    FAIL() << "sampled_data: 3 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("filter.sampled_data"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace relsafe
