// counterexample.hpp: Example 1 comes out of the tool as a small exact instance, the replay shows the
// collision, the replay's scenario file reproduces it through the loader; and core's `offset`
// estimator (added for the replay): p̂ = p − e at every step, validated like every scenario key.
#include "relsafe/verify/counterexample.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>  // getpid

#include "relsafe/sim/input_error.hpp"
#include "relsafe/testing/bundled.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::verify;
namespace fs = std::filesystem;

using relsafe::testing::bundled;

CounterexampleOptions options() {
  CounterexampleOptions o;
  o.search.budget = 6000;
  o.search.seed = 1;
  return o;
}

const Counterexample& example1_counterexample() {
  static const Counterexample cx = build_counterexample(ClaimId::cor1_boundary, bundled("example1"), 1, options());
  return cx;
}

TEST(Counterexample, Example1ComesOutOfTheTool) {
  const Counterexample& cx = example1_counterexample();
  ASSERT_TRUE(cx.found);
  EXPECT_TRUE(cx.exact.counterexample());
  // Small exact numbers: every coordinate a fraction with a small denominator.
  for (const ExactNumber& x : cx.witness) {
    ASSERT_TRUE(x.is_ratio());
    EXPECT_LE(x.den, 100);
  }
  const ClaimValues<double> v = evaluate(cx.claim, approximations(cx.witness));
  const Vec2 p_hat = v.quantities[0], p = v.quantities[2], vel = v.quantities[3];
  EXPECT_NEAR(p.norm(), 1.0, 1e-15);  // the truth on the boundary ‖p‖ = 2R
  EXPECT_GT(p_hat.norm(), 1.0);       // the estimate outside it
  EXPECT_GT(p.dot(vel), 0.0);         // the admitted input moves towards the other robot
  EXPECT_GE(cx.exact.violation, 0.5 * cx.search.max_violation.value());
  const std::string text = describe(cx, bundled("example1"));
  EXPECT_NE(text.find("COUNTEREXAMPLE"), std::string::npos);
  EXPECT_NE(text.find("[FAILS] p^T v <= 0 (4.19)"), std::string::npos);
  EXPECT_NE(text.find("hypotheses (all hold exactly)"), std::string::npos);
}

TEST(Counterexample, NoneForATheorem) {
  const Counterexample cx = build_counterexample(ClaimId::prop2_boundary, bundled("example1"), 1, options());
  EXPECT_FALSE(cx.found);
  EXPECT_NE(describe(cx, bundled("example1")).find("no counterexample found"), std::string::npos);
  EXPECT_TRUE(replay_counterexample(cx, bundled("example1")).rows.empty());
}

TEST(Counterexample, EverywhereFormStartsOutOfCollision) {
  const Counterexample cx = build_counterexample(ClaimId::cor1_everywhere, bundled("thesis-4.4"), 1, options());
  ASSERT_TRUE(cx.found);
  EXPECT_TRUE(cx.truth_in_safe_set);
  const ClaimValues<double> v = evaluate(cx.claim, approximations(cx.witness));
  EXPECT_GE(barrier_h(Vec2(v.quantities[2]), 0.5), 0.0);
}

TEST(Replay, ShowsTheCollisionAndTheFailedBoundaryCondition) {
  const ParameterSet ps = bundled("example1");
  const ReplayResult rr = replay_counterexample(example1_counterexample(), ps);
  ASSERT_FALSE(rr.rows.empty());
  EXPECT_TRUE(rr.collision);
  EXPECT_GE(rr.time_below_2R, 0.0);
  EXPECT_LT(rr.min_distance, 2.0 * ps.R);
  EXPECT_TRUE(rr.boundary_condition_failed);
  EXPECT_GT(rr.max_boundary_value, 0.0);
  // At t = 0 the robots apply the witness's input (admitted at the estimate): pᵀv > 0 on ‖p‖ = 2R.
  EXPECT_NEAR(rr.rows.front().distance, 1.0, 1e-9);
  EXPECT_GT(rr.rows.front().boundary_value[0], 0.0);
  EXPECT_LE(rr.rows.front().estimate_constraint[0], 1e-12);
}

/// A scratch directory of this test in this process: ctest runs tests in parallel, each in its own
/// process, and two tests writing one shared path would read each other's files.
fs::path scratch_dir(const std::string& tag) {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  return fs::temp_directory_path() /
         (tag + "_" + t->test_suite_name() + "_" + t->name() + "_" + std::to_string(::getpid()));
}

TEST(Replay, ScenarioFileReproducesTheReplay) {
  const ParameterSet ps = bundled("example1");
  const ReplayResult rr = replay_counterexample(example1_counterexample(), ps);
  const fs::path dir = scratch_dir("relsafe_replay_test");
  fs::create_directories(dir);
  const fs::path file = dir / "scenario.yaml";
  std::ofstream(file) << rr.scenario_yaml;
  const std::vector<Scenario> sc = load_scenario(file.string());
  ASSERT_EQ(sc.size(), 1u);
  EXPECT_EQ(sc[0].estimator.kind, EstimatorKind::offset);
  const RunResult run = simulate_run(sc[0], sc[0].seed, false);
  EXPECT_NEAR(run.summary.min_distance, rr.min_distance, 1e-9);
  fs::remove_all(dir);
}

TEST(ParameterSetYaml, RoundTripsThroughTheLoader) {
  const ParameterSet ps = bundled("thesis-5.2");
  const ParameterSet back = parse_parameter_set(parameter_set_yaml(ps, false), "round-trip");
  EXPECT_EQ(back.R, ps.R);
  EXPECT_EQ(back.kb, ps.kb);
  EXPECT_EQ(back.gamma, ps.gamma);
  EXPECT_EQ(back.m2, ps.m2);
  EXPECT_EQ(back.limits.v.lo, ps.limits.v.lo);
  EXPECT_EQ(back.range_noise.kind, ps.range_noise.kind);
  EXPECT_EQ(back.range_noise.scale, ps.range_noise.scale);
  EXPECT_EQ(back.tags1, ps.tags1);
}

// ---- core: the `offset` estimator kind ----
std::string offset_scenario(const std::string& estimator) {
  return "params: " + relsafe::testing::example_path("params/thesis-4.4.yaml") +
         "\n"
         "robots:\n  - {start: [0, 0, 0], goal: [3, 0, 0]}\n  - {start: [3, 0.5, 3.14159], goal: [0, 0.5, 3.14159]}\n"
         "estimator: " +
         estimator + "\nsimulation: {duration: 5, seed: 3}\n";
}

std::vector<Scenario> load_text(const std::string& text) {
  const fs::path dir = scratch_dir("relsafe_offset_test");
  fs::create_directories(dir);
  const fs::path file = dir / "scenario.yaml";
  std::ofstream(file) << text;
  std::vector<Scenario> sc = load_scenario(file.string());
  fs::remove_all(dir);
  return sc;
}

TEST(OffsetEstimator, EstimateIsTruthMinusTheConstantError) {
  const std::vector<Scenario> sc = load_text(offset_scenario("{kind: offset, error: [[0.2, -0.1], [0.0, 0.3]]}"));
  ASSERT_EQ(sc.size(), 1u);
  EXPECT_EQ(sc[0].estimator.kind, EstimatorKind::offset);
  const RunResult run = simulate_run(sc[0], 3, true);
  ASSERT_FALSE(run.steps.empty());
  const std::array<Vec2, 2> e{Vec2(0.2, -0.1), Vec2(0.0, 0.3)};
  for (const StepRecord& st : run.steps)
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR((st.rel_true[i].head<2>() - st.rel_hat[i].head<2>() - e[static_cast<std::size_t>(i)]).norm(), 0.0,
                  1e-12);
      EXPECT_EQ(st.rel_hat[i](2), st.rel_true[i](2));
      EXPECT_NEAR(st.pos_error[i], e[static_cast<std::size_t>(i)].norm(), 1e-12);
    }
  // The default is the EKF, whose error varies.
  const std::vector<Scenario> ekf = load_text(offset_scenario("{Ts: 0.25}"));
  EXPECT_EQ(ekf[0].estimator.kind, EstimatorKind::ekf);
}

TEST(OffsetEstimator, Validation) {
  auto message = [](const std::string& estimator) {
    try {
      load_text(offset_scenario(estimator));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{kind: offset}").find("estimator.error"), std::string::npos);
  EXPECT_NE(message("{kind: offset, error: [[0.1, 0.2]]}").find("estimator.error"), std::string::npos);
  EXPECT_NE(message("{kind: offset, error: [[0.1, 0.2], [0.1, .nan]]}").find("estimator.error[1][1]"),
            std::string::npos);
  EXPECT_NE(message("{kind: ekf, error: [[0.1, 0.2], [0.1, 0.2]]}").find("unless kind is offset"), std::string::npos);
  EXPECT_NE(message("{kind: kalman}").find("one of ekf, offset"), std::string::npos);
}

}  // namespace
