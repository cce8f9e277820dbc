// The N-robot simulator (docs/swarm.md): two robots follow the two-robot filter exactly, results do not
// depend on the threads of a run, the sensing range decides who has an estimator, unicycles move as
// unicycles, a constructed deadlock is detected, the swarm metrics match their definitions, and bad
// swarm input is refused with the file, the key and what was expected.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "relsafe/core/random.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/sim/summary_json.hpp"
#include "relsafe/testing/bundled.hpp"

namespace relsafe {
namespace {

/// The parameter set of §4.4 (R = 0.5 m, two tags per robot on its body x axis).
std::string params_line() { return "params: " + testing::example_path("params/thesis-4.4.yaml") + "\n"; }

Scenario one(const std::string& body, const std::string& name = "swarm_test.yaml") {
  return parse_scenario(params_line() + body, name).front();
}

/// Every step of every robot, kept.
struct SwarmCollector final : StepSink {
  std::vector<double> t, min_distance;
  std::vector<std::array<int, 2>> closest_pair;
  std::vector<std::vector<RobotStep>> robots;
  void swarm_step(const SwarmStep& st, bool) override {
    t.push_back(st.t);
    min_distance.push_back(st.min_distance);
    closest_pair.push_back({st.closest_pair[0], st.closest_pair[1]});
    robots.emplace_back(st.robots.begin(), st.robots.end());
  }
};

/// A swarm's settings after its `swarm:` line: §4.4.2 noise, Prop 2, 20 s.
const std::string kSwarmSettings = R"(
sensing: {range: 4.0}
start_jitter: 0.05
controller: {kind: proportional, Kp: 0.1}
estimator: {Ts: 0.25, Q: 0.0025, V: 0.01, P0: 0.1}
noise: {velocity: {kind: uniform, linear: 0.05, angular: 0.05}}
filter: {family: prop2, activation_range: 2.0}
simulation: {duration: 20}
)";
const std::string kCircle8 = "swarm: {layout: circle_swap, count: 8, radius: 3.0}" + kSwarmSettings;

TEST(SwarmSimulation, TwoRobotsFollowTheTwoRobotFilterExactly) {
  // Robot 1's filtered velocity at every step is filter_velocity at its own estimate and smallest range.
  for (const char* family : {"cor1", "prop2", "thm6"}) {
    const Scenario sc = one(std::string(R"(
robots:
  - {start: [0.1, 3.0, 0.0], goal: [0.0, -3.0, 0.0]}
  - {start: [0.0, -3.0, 3.141592653589793], goal: [0.0, 3.0, 3.141592653589793]}
controller: {kind: proportional, Kp: 0.05}
estimator: {Ts: 0.25, Q: 0.0025, V: 0.01, P0: 0.1}
noise: {velocity: {kind: uniform, linear: 0.05, angular: 0.05}}
filter: {family: )") + family +
                            R"(, activation_range: 2.0}
simulation: {duration: 60}
)");
    const RunResult r = simulate_run(sc, 7, true);
    ASSERT_EQ(r.steps.size(), 241u);
    FilterConfig cfg;
    cfg.family = sc.filter.family;
    cfg.box = sc.params.limits.v;
    cfg.activation_range = sc.filter.activation_range;
    int active = 0;
    for (std::size_t k = 0; k + 1 < r.steps.size(); ++k) {
      const StepRecord& s = r.steps[k];
      cfg.params = condition_params_at(sc, 0, s.t);
      double min_range = s.ranges1[0];
      for (int m = 1; m < s.num_ranges; ++m) min_range = std::min(min_range, s.ranges1[static_cast<std::size_t>(m)]);
      // Thm 6 takes its moments from the EKF's covariance: tr P_pp is recorded, the off-diagonal is not, so
      // the check passes a covariance with the recorded trace (the moments depend on the trace only).
      const Mat2 P = 0.5 * s.trace_Ppp[0] * Mat2::Identity();
      const FilterOutput fo = filter_velocity(cfg, s.v_ref[0], s.rel_hat[0].head<2>(), min_range, P);
      EXPECT_EQ(fo.v, s.v[0]) << family << " step " << k;
      EXPECT_EQ(fo.active, s.active[0]);
      active += s.active[0] ? 1 : 0;
    }
    EXPECT_GT(active, 5) << family;  // the robots met: the filter was exercised
    EXPECT_EQ(r.summary.robots, 2);
    EXPECT_EQ(r.summary.pair_min_distance.size(), 1u);
    EXPECT_EQ(r.summary.pair_min_distance[0], r.summary.min_distance);
  }
}

TEST(SwarmSimulation, SameBitsForAnyThreadCountInsideARun) {
  // 40 and 41 robots (the rows of the every-pair metrics of an even and an odd swarm): a run of fewer than
  // 32 keeps its phases on one thread (the hand-over costs more than it saves).
  for (const int count : {40, 41}) {
    Scenario crowd = one("swarm: {layout: random_swap, count: " + std::to_string(count) +
                         ", region: [[-9, 9], [-9, 9]], spacing: 1.5, seed: 3}" + kSwarmSettings);
    crowd.filter.family = Family::thm6;
    crowd.duration = 8.0;
    SwarmCollector a;
    const RunResult ra = simulate_run(crowd, 3, &a, 1);
    EXPECT_GT(ra.summary.active_steps, 0);  // the filters acted: their outputs are compared
    for (const int threads : {2, 3}) {
      SwarmCollector b;
      const RunResult rb = simulate_run(crowd, 3, &b, threads);
      ASSERT_EQ(a.robots.size(), b.robots.size());
      for (std::size_t k = 0; k < a.robots.size(); ++k) {
        EXPECT_EQ(a.closest_pair[k], b.closest_pair[k]) << count << " robots, " << threads << " threads, step " << k;
        EXPECT_EQ(a.min_distance[k], b.min_distance[k]);
        for (std::size_t i = 0; i < a.robots[k].size(); ++i) {
          EXPECT_EQ(a.robots[k][i].pose.p, b.robots[k][i].pose.p);
          EXPECT_EQ(a.robots[k][i].v, b.robots[k][i].v);
          EXPECT_EQ(a.robots[k][i].max_pos_error, b.robots[k][i].max_pos_error);
          EXPECT_EQ(a.robots[k][i].nearest, b.robots[k][i].nearest);
        }
      }
      EXPECT_EQ(ra.summary.min_distance, rb.summary.min_distance);
      EXPECT_EQ(ra.summary.moments.C, rb.summary.moments.C);
      EXPECT_EQ(ra.summary.estimation[5].rms, rb.summary.estimation[5].rms);
      EXPECT_EQ(ra.summary.pair_min_distance, rb.summary.pair_min_distance);
      EXPECT_EQ(ra.summary.wrong_basin_steps, rb.summary.wrong_basin_steps);
    }
  }
  // A campaign: the same totals for 1 and 2 workers.
  const Scenario sc = one(kCircle8);
  CampaignOptions o1, o2;
  o1.runs = o2.runs = 3;
  o1.threads = 1;
  o2.threads = 2;
  EXPECT_EQ(run_campaign(sc, o1).totals.mean_min_distance, run_campaign(sc, o2).totals.mean_min_distance);
}

/// A sink of the two-robot steps only (as a campaign's runs beyond --series): no swarm steps.
struct NoSwarmSteps final : StepSink {
  int swarm_steps = 0;
  void swarm_step(const SwarmStep&, bool) override { ++swarm_steps; }
  bool wants_swarm_steps() const override { return false; }
};

TEST(SwarmSimulation, ASinkWithoutSwarmStepsChangesNothingElse) {
  Scenario crowd = one("swarm: {layout: random_swap, count: 41, region: [[-9, 9], [-9, 9]], spacing: 1.5, seed: 3}" +
                       kSwarmSettings);
  crowd.duration = 6.0;
  SwarmCollector all;
  NoSwarmSteps none;
  const RunResult a = simulate_run(crowd, 5, &all, 2);
  const RunResult b = simulate_run(crowd, 5, &none, 2);
  const RunResult c = simulate_run(crowd, 5, nullptr, 2);
  EXPECT_EQ(none.swarm_steps, 0);
  ASSERT_EQ(all.robots.size(), static_cast<std::size_t>(a.summary.steps) + 1);  // and the final state
  EXPECT_EQ(run_summary_json(a.summary, 0).dump(), run_summary_json(b.summary, 0).dump());
  EXPECT_EQ(run_summary_json(a.summary, 0).dump(), run_summary_json(c.summary, 0).dump());
  // The nearest robot, when it is computed: the smallest centre distance to every other robot.
  for (const std::size_t k : {std::size_t{0}, all.robots.size() / 2, all.robots.size() - 1}) {
    const std::vector<RobotStep>& step = all.robots[k];
    for (std::size_t i = 0; i < step.size(); ++i) {
      double nearest = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < step.size(); ++j)
        if (j != i) nearest = std::min(nearest, (step[i].pose.p - step[j].pose.p).norm());
      EXPECT_NEAR(step[i].nearest, nearest, 1e-12) << "step " << k << ", robot " << i;
    }
  }
}

TEST(SwarmSimulation, SensingRangeDecidesTheNeighbours) {
  for (const bool finite : {true, false}) {
    Scenario sc = one(kCircle8);
    if (!finite) sc.swarm.sensing_range = std::numeric_limits<double>::infinity();
    SwarmCollector c;
    simulate_run(sc, 5, &c, 1);
    int changed = 0;
    for (std::size_t k = 0; k < c.robots.size(); ++k)
      for (std::size_t i = 0; i < c.robots[k].size(); ++i) {
        int within = 0;
        for (std::size_t j = 0; j < c.robots[k].size(); ++j)
          if (j != i && (c.robots[k][j].pose.p - c.robots[k][i].pose.p).squaredNorm() <=
                            sc.swarm.sensing_range * sc.swarm.sensing_range)
            ++within;
        EXPECT_EQ(c.robots[k][i].neighbours, within) << "step " << k << " robot " << i;
        if (k > 0) changed += c.robots[k][i].neighbours != c.robots[k - 1][i].neighbours ? 1 : 0;
      }
    // The circle of radius 3 with a 4 m range: the far side comes within range as the robots converge.
    if (finite) EXPECT_GT(changed, 0);
    else EXPECT_EQ(changed, 0);
  }
}

TEST(SwarmSimulation, EstimatorsAreCreatedInRangeAndDroppedOutOfRange) {
  // Robot 3 starts next to robot 1 and leaves; robot 2 starts far and comes; the metrics see every pair.
  const Scenario sc = one(R"(
robots:
  - {start: [0.0, 0.0, 0.0], goal: [0.0, 0.0, 0.0]}
  - {start: [9.0, 0.0, 0.0], goal: [2.5, 0.0, 0.0]}
  - {start: [0.0, 2.0, 0.0], goal: [0.0, 9.0, 0.0]}
sensing: {range: 4.0}
controller: {kind: proportional, Kp: 0.2}
filter: {family: cor1}
simulation: {duration: 30}
)");
  SwarmCollector c;
  const RunResult r = simulate_run(sc, 1, &c, 1);
  EXPECT_EQ(c.robots.front()[0].neighbours, 1);  // robot 3 only
  EXPECT_EQ(c.robots.back()[0].neighbours, 1);   // robot 2 only
  EXPECT_EQ(c.robots.front()[1].neighbours, 0);
  EXPECT_EQ(c.robots.back()[2].neighbours, 0);
  // Every pair's minimum over the run, from the recorded poses.
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) {
      double lo = std::numeric_limits<double>::infinity();
      for (const auto& st : c.robots)
        lo = std::min(lo, (st[static_cast<std::size_t>(j)].pose.p - st[static_cast<std::size_t>(i)].pose.p).norm());
      EXPECT_NEAR(r.summary.pair_min_distance[pair_index(i, j, 3)], lo, 1e-12);
    }
  EXPECT_EQ(r.summary.min_distance, *std::min_element(c.min_distance.begin(), c.min_distance.end()));
}

TEST(SwarmSimulation, ClosestPairIsTheFirstOfThePairOrderAtATie) {
  // Robots 0 and 5 and robots 1 and 2 exactly 1.5 m apart (axis-aligned, heading 0: exact distances), the
  // others far: the step's closest pair is (0, 5), the first in (i, j) order, for an odd and an even swarm.
  for (const int count : {7, 8}) {
    const double x[] = {0.0, 10.0, 11.5, 20.0, 30.0, 1.5, 40.0, 50.0};
    std::string robots = "robots:\n";
    for (int i = 0; i < count; ++i) {
      const std::string p = std::to_string(x[i]) + ", 0.0, 0.0";
      robots += "  - {start: [" + p + "], goal: [" + p + "]}\n";
    }
    const Scenario sc = one(robots + "sensing: {range: 4.0}\nfilter: {family: cor1}\nsimulation: {duration: 1}\n");
    SwarmCollector c;
    simulate_run(sc, 1, &c, 1);
    ASSERT_FALSE(c.closest_pair.empty());
    EXPECT_EQ(c.min_distance.front(), 1.5) << count;
    EXPECT_EQ(c.closest_pair.front(), (std::array<int, 2>{0, 5})) << count;
  }
}

TEST(SwarmSimulation, UnicyclesMoveAsUnicycles) {
  const Scenario sc = one(R"(
model: {kind: unicycle, offset: 0.1}
robots:
  - {start: [-3.0, 0.1, 0.0], goal: [3.0, 0.0, 0.0]}
  - {start: [3.0, -0.1, 3.141592653589793], goal: [-3.0, 0.0, 0.0]}
  - {start: [0.0, 3.0, -1.5707963267948966], goal: [0.0, -3.0, 0.0]}
controller: {kind: proportional, Kp: 0.2}
estimator: {init: {kind: truth}}
noise: {velocity: {kind: none}}
filter: {family: cor1, activation_range: 2.0}
simulation: {duration: 60}
)");
  ASSERT_EQ(sc.swarm.model[2].kind, RobotModelKind::unicycle);
  SwarmCollector c;
  const RunResult r = simulate_run(sc, 2, &c, 1);
  const double l = 0.1;
  double turned = 0.0;
  for (std::size_t k = 0; k + 1 < c.robots.size(); ++k)
    for (std::size_t i = 0; i < 3; ++i) {
      const RobotStep& s = c.robots[k][i];
      // Exact unicycle motion: constant (v, ω) over T_s, no sideways velocity.
      const Pose2 next = integrate_pose(s.pose, Twist2{Vec2(s.forward, 0.0), s.omega}, sc.estimator.Ts);
      EXPECT_EQ(next.p, c.robots[k + 1][i].pose.p);
      // The filtered offset-point velocity is (v, l ω), inside the unicycle's box.
      EXPECT_NEAR(s.v.x(), s.forward, 1e-15);
      EXPECT_NEAR(s.v.y(), l * s.omega, 1e-15);
      EXPECT_LE(std::abs(s.omega), 0.15 + 1e-12);
      EXPECT_LE(std::abs(s.forward), 0.5 + 1e-12);
      turned = std::max(turned, std::abs(s.omega));
    }
  EXPECT_GT(turned, 0.01);
  EXPECT_EQ(r.summary.collision_steps, 0);
}

TEST(SwarmSimulation, DetectsAConstructedDeadlock) {
  // Two robots head-on on one line, no noise, exact estimates: Cor 1 stops them facing each other.
  const std::string base = R"(
robots:
  - {start: [-3.0, 0.0, 0.0], goal: [3.0, 0.0, 0.0]}
  - {start: [3.0, 0.0, 0.0], goal: [-3.0, 0.0, 0.0]}
  - {start: [0.0, 8.0, 0.0], goal: [0.0, 8.0, 0.0]}
controller: {kind: proportional, Kp: 0.2}
estimator: {init: {kind: truth}}
noise: {velocity: {kind: none}}
simulation: {duration: 80, deadlock: {progress: 0.05, time: 10}}
)";
  const Scenario stuck = one(base + "filter: {family: cor1, activation_range: 3.0}\n");
  Scenario exact = stuck;
  exact.params.range_noise = NoiseModel::none();
  const RunResult r = simulate_run(exact, 1, false);
  EXPECT_EQ(r.summary.deadlocked_robots, 2);
  EXPECT_GE(r.summary.deadlock_time[0], 0.0);
  EXPECT_GE(r.summary.deadlock_time[1], 0.0);
  EXPECT_LT(r.summary.deadlock_time[2], 0.0);  // at its goal from the start
  EXPECT_EQ(r.summary.robots_at_goal, 1);
  EXPECT_EQ(r.summary.collision_steps, 0);
  // Without a filter they pass through each other (colliding) and reach their goals: no deadlock.
  Scenario free = exact;
  free.filter.family = Family::none;
  const RunResult f = simulate_run(free, 1, false);
  EXPECT_EQ(f.summary.deadlocked_robots, 0);
  EXPECT_EQ(f.summary.robots_at_goal, 3);
  EXPECT_GT(f.summary.collision_steps, 0);
  EXPECT_EQ(f.summary.collision_pairs, 1);
}

TEST(SwarmScenario, GeneratorsAreDeterministicAndValid) {
  const Scenario c = one(kCircle8);
  ASSERT_EQ(robot_count(c), 8);
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(c.start[static_cast<std::size_t>(i)].p.norm(), 3.0, 1e-12);
    EXPECT_NEAR((c.start[static_cast<std::size_t>(i)].p + c.tasks[static_cast<std::size_t>(i)].goal.p).norm(), 0.0,
                1e-12);
  }
  const std::string rnd = R"(
swarm: {layout: random_swap, count: 30, region: [[-8, 8], [-8, 8]], spacing: 1.5, seed: 4}
)";
  const Scenario a = one(rnd), b = one(rnd);
  ASSERT_EQ(robot_count(a), 30);
  for (int i = 0; i < 30; ++i) {
    const auto u = static_cast<std::size_t>(i);
    EXPECT_EQ(a.start[u].p, b.start[u].p);
    EXPECT_NE(a.tasks[u].goal.p, a.start[u].p);  // everyone moves
    for (int j = 0; j < i; ++j) EXPECT_GE((a.start[u].p - a.start[static_cast<std::size_t>(j)].p).norm(), 1.5);
  }
  // The same starts whatever the compiler: the first draw (always kept) is y, then x, then the heading, one
  // draw per statement (a constructor's arguments are evaluated in an unspecified order).
  Rng rng(4);
  const double y0 = rng.uniform(-8, 8), x0 = rng.uniform(-8, 8),
               psi0 = rng.uniform(-std::numbers::pi, std::numbers::pi);
  EXPECT_EQ(a.start[0].p, Vec2(x0, y0));
  EXPECT_EQ(a.start[0].psi, psi0);
  // Tags: the parameter set's rule (robots 1, 3, ... tags1; 2, 4, ... tags2) unless a robot has its own.
  const Scenario t = one(R"(
robots:
  - {start: [0, 0, 0]}
  - {start: [3, 0, 0]}
  - {start: [6, 0, 0], tags: [[0.1, 0.1], [0.1, -0.1], [-0.1, 0.0]]}
shares: [{pair: [1, 3], w: [0.25, 0.75]}]
)");
  EXPECT_EQ(t.swarm.tags[2].cols(), 3);
  EXPECT_EQ(pair_layout(t, 0, 2).num_ranges(), 6);
  EXPECT_EQ(pair_share(t, 0, 2), 0.25);
  EXPECT_EQ(pair_share(t, 2, 0), 0.75);
  EXPECT_EQ(pair_share(t, 1, 2), 0.5);
}

TEST(SwarmScenario, BadInputIsRefusedWithTheKey) {
  const auto refused = [](const std::string& body, const std::string& key, const std::string& what) {
    try {
      one(body, "bad.yaml");
      ADD_FAILURE() << "accepted: " << body;
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "bad.yaml") << body;
      EXPECT_EQ(e.key(), key) << body;
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused("robots: [{start: [0, 0, 0]}]\n", "robots", "2 to");
  refused("robots: [{start: [0, 0, 0]}, {start: [0, 0, 1]}]\n", "robots[1].start", "2R");
  refused("robots: [{start: [0, 0, 0]}, {start: [3, 0, 0], tags: []}]\n", "robots[1].tags", "tag positions");
  refused(
      "robots: [{start: [0, 0, 0]}, {start: [3, 0, 0]}, {start: [6, 0, 0]}]\n"
      "shares: [{pair: [1, 2], w: [0.5, 0.6]}]\n",
      "shares[0].w", "w_ij + w_ji = 1");
  refused(
      "robots: [{start: [0, 0, 0]}, {start: [3, 0, 0]}, {start: [6, 0, 0]}]\n"
      "shares: [{pair: [1, 4], w: [0.5, 0.5]}]\n",
      "shares[0].pair[1]", "1 to 3");
  refused("swarm: {layout: circle_swap, count: 8, radius: 3}\nsensing: {range: 0}\n", "sensing.range", "> 0");
  refused("swarm: {layout: circle_swap, count: 8, radius: 3}\nsensing: {range: -1}\n", "sensing.range", "> 0");
  refused("swarm: {layout: circle_swap, count: 1, radius: 3}\n", "swarm.count", "2 to");
  refused("swarm: {layout: circle_swap, count: 8, radius: 0.5}\n", "swarm", "2R");
  refused("swarm: {layout: grid, count: 8}\n", "swarm.layout", "circle_swap");
  refused("swarm: {layout: random_swap, count: 200, region: [[0, 3], [0, 3]]}\n", "swarm.region", "fit");
  refused("swarm: {layout: circle_swap, count: 8, radius: 3}\nmodel: {kind: unicycle, offset: 0.5}\n", "model.offset",
          "0 < l < R");
  refused("swarm: {layout: circle_swap, count: 8, radius: 3}\nfilter: {family: centralized}\n", "filter.family",
          "two-robot");
  refused("robots: [{start: [0, 0, 0]}, {start: [3, 0, 0]}]\nsensing: {range: 4}\n", "sensing.range", "inf");
  refused("swarm: {layout: random_swap, count: 300, region: [[-60, 60], [-60, 60]]}\n", "sensing.range",
          "finite sensing range");
  refused("robots: [{start: [0, 0, 0]}, {start: [3, 0, 0]}]\nswarm: {layout: circle_swap, count: 8, radius: 3}\n",
          "swarm", "either");
  refused(
      "swarm: {layout: circle_swap, count: 8, radius: 3}\n"
      "estimator: {bias: {kind: constant, offset: [0.1, 0.1, 0.1, 0.1]}}\n",
      "estimator.bias", "more than two robots");
}

}  // namespace
}  // namespace relsafe
