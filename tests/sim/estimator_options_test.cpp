// The estimator options as scenario keys (estimator.prediction, .process_noise, .update, .common_mode,
// .bias): read into the EkfConfig, validated with the key named, the thesis form by default, and robot
// 2's estimator the swap of robot 1's in the simulator.
#include <gtest/gtest.h>

#include "relsafe/sim/estimator_options.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/testing/bundled.hpp"

namespace relsafe {
namespace {

/// A scenario over the bundled §4.4 parameter set with `estimator` as given (flow YAML).
std::string scenario_text(const std::string& estimator,
                          const std::string& robots =
                              "[{start: [0.1, 3.0, 0.0], goal: [0.0, -3.0, 0.0]}, "
                              "{start: [0.0, -3.0, 3.14159], goal: [0.0, 3.0, 3.14159]}]") {
  return "name: t\nparams: " + testing::example_path("params/thesis-4.4.yaml") + "\nrobots: " + robots +
         "\nestimator: " + estimator + "\nsimulation: {duration: 20}\n";
}

EstimatorSettings estimator_of(const std::string& estimator) {
  return parse_scenario(scenario_text(estimator), "s.yaml").front().estimator;
}

void expect_error(const std::string& estimator, const std::string& key, const std::string& what) {
  try {
    estimator_of(estimator);
    ADD_FAILURE() << "no error for " << estimator;
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(ScenarioEstimatorOptions, DefaultIsTheThesisForm) {
  const EkfConfig c = estimator_of("{Ts: 0.25}").ekf;
  const EkfConfig t = EkfConfig::thesis();
  EXPECT_EQ(c.prediction, t.prediction);
  EXPECT_EQ(c.process_noise, t.process_noise);
  EXPECT_EQ(c.update, t.update);
  EXPECT_EQ(c.common_mode_variance, 0.0);
  EXPECT_EQ(c.bias.kind, RangeBias::Kind::none);
  EXPECT_EQ(c.Q, t.Q);
}

TEST(ScenarioEstimatorOptions, EveryKeyIsRead) {
  const EkfConfig c =
      estimator_of(
          "{prediction: exact_se2, process_noise: {kind: continuous, linear: [0.001, 0.002], angular: 0.003}, "
          "update: sequential, common_mode: 0.004, bias: {kind: affine, offset: [0.1, 0.2, 0.3, 0.4], slope: -0.02}}")
          .ekf;
  EXPECT_EQ(c.prediction, EkfPrediction::exact_se2);
  EXPECT_EQ(c.process_noise, ProcessNoise::continuous);
  EXPECT_EQ(c.noise_density[0].linear, 0.001);
  EXPECT_EQ(c.noise_density[1].linear, 0.002);
  EXPECT_EQ(c.noise_density[1].angular, 0.003);
  EXPECT_EQ(c.update, EkfUpdate::sequential);
  EXPECT_EQ(c.common_mode_variance, 0.004);
  ASSERT_EQ(c.bias.kind, RangeBias::Kind::affine);
  EXPECT_EQ(c.bias.offset(3), 0.4);
  EXPECT_EQ(c.bias.slope(2), -0.02);
  const EkfConfig q = estimator_of("{process_noise: {kind: per_step, Q: [1, 2, 3, 4, 5, 6]}}").ekf;
  EXPECT_EQ(q.Q(4, 4), 5.0);
  EXPECT_EQ(q.Q(0, 1), 0.0);
}

TEST(ScenarioEstimatorOptions, EveryKeyIsValidated) {
  expect_error("{prediction: euler}", "estimator.prediction", "one of euler_thesis or exact_se2");
  expect_error("{update: batch}", "estimator.update", "joint or sequential");
  expect_error("{common_mode: -1}", "estimator.common_mode", "a finite number >= 0");
  expect_error("{process_noise: {kind: white}}", "estimator.process_noise.kind", "per_step or continuous");
  expect_error("{process_noise: {kind: per_step, linear: 1}}", "estimator.process_noise.linear", "unknown key");
  expect_error("{process_noise: {kind: continuous, linear: [1, 2, 3]}}", "estimator.process_noise.linear",
               "a list [robot 1, robot 2]");
  expect_error("{process_noise: {kind: continuous, angular: -1}}", "estimator.process_noise.angular", ">= 0");
  expect_error("{Q: 0.0025, process_noise: {kind: per_step, Q: 0.1}}", "estimator.process_noise.Q", "given once");
  expect_error("{Q: 0.0025, process_noise: {kind: continuous}}", "estimator.process_noise.kind", "per_step when");
  expect_error("{bias: {kind: constant, offset: [0.1, 0.2]}}", "estimator.bias.offset", "a list of 4");
  expect_error("{bias: {kind: constant, offset: 0.1, slope: 0.0}}", "estimator.bias.slope", "unknown key");
  expect_error("{bias: {kind: affine, offset: 0.1, slope: -1}}", "estimator.bias.slope", "a slope > -1");
  expect_error("{bias: {kind: affine, offset: 0.1}}", "estimator.bias.slope", "a number");
  expect_error("{bias: 0.1}", "estimator.bias", "a mapping");
  expect_error("{predicton: exact_se2}", "estimator.predicton", "unknown key");
}

// Robot 2's EKF gets robot 1's settings swapped: two runs with the robots exchanged, and the per-robot
// densities exchanged with them, give robot 1's estimates of the first as robot 2's of the second.
TEST(ScenarioEstimatorOptions, RobotTwoRunsTheSwappedConfiguration) {
  const std::string est =
      "{Ts: 0.5, P0: 0.1, init: {kind: scaled, scale: 0.8}, prediction: exact_se2, update: sequential, "
      "process_noise: {kind: continuous, linear: [%A, %B], angular: [%B, %A]}}";
  auto text = [&](bool exchanged) {
    std::string e = est;
    const std::string a = exchanged ? "0.02" : "0.0001", b = exchanged ? "0.0001" : "0.02";
    e.replace(e.find("%A"), 2, a);
    e.replace(e.find("%B"), 2, b);
    e.replace(e.find("%B"), 2, b);
    e.replace(e.find("%A"), 2, a);
    const std::string r1 = "{start: [0.3, 3.0, 0.2], goal: [0.0, -3.0, 0.0]}",
                      r2 = "{start: [0.0, -3.0, 3.0], goal: [0.5, 3.0, 3.1]}";
    return scenario_text(e, exchanged ? "[" + r2 + ", " + r1 + "]" : "[" + r1 + ", " + r2 + "]") +
           "noise: {velocity: {kind: none}}\nset: {params.sensors.range_noise: {kind: none}}\n";
  };
  const Scenario a = parse_scenario(text(false), "a.yaml").front();
  const Scenario b = parse_scenario(text(true), "b.yaml").front();
  const RunResult ra = simulate_run(a, 1, true), rb = simulate_run(b, 1, true);
  ASSERT_EQ(ra.steps.size(), rb.steps.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < ra.steps.size(); ++k)
    worst = std::max(worst, (ra.steps[k].rel_hat[0] - rb.steps[k].rel_hat[1]).cwiseAbs().maxCoeff());
  EXPECT_LE(worst, 1e-9);
  // The comparison means something: the estimates are not the truth, and the densities change them.
  EXPECT_GT((ra.steps[8].rel_hat[1] - ra.steps[8].rel_true[1]).norm(), 1e-3);
  Scenario same = a;
  same.estimator.ekf.noise_density[1] = same.estimator.ekf.noise_density[0];
  const RunResult rs = simulate_run(same, 1, true);
  EXPECT_GT((rs.steps[8].rel_hat[1] - ra.steps[8].rel_hat[1]).norm(), 1e-6);
}

}  // namespace
}  // namespace relsafe
