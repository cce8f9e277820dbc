// The synthetic log generator (synthetic_log.hpp) and replay on its logs: the properties the generator
// promises (bias in distance, correlation across pairs, turn rates, no lateral velocity, determinism),
// the bias and noise calibration in and out of sample, gate lock-out detection and recovery, robot 2's
// view, the twin-aware estimator's wrong-basin count, the burn-in and the calibration window's checks.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "relsafe/core/mirror_twin.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/replay.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/sim/statistics.hpp"
#include "relsafe/sim/synthetic_log.hpp"
#include "relsafe/sim/uwb_log.hpp"
#include "relsafe/testing/bundled.hpp"

namespace relsafe {
namespace {

class SyntheticLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("relsafe_synth_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    spec_ = load_synthetic_log_spec(testing::example_path("synthetic/two-robots-hexagon.yaml"));
    spec_.duration = 300.0;
    ps_ = load_parameter_set(spec_.params_file);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string generate(const SyntheticLogSpec& s, SyntheticLogSummary* summary = nullptr) {
    std::string text;
    const SyntheticLogSummary sum = write_synthetic_log(s, ps_, "", [&](const std::string& t) { text += t; });
    if (summary) *summary = sum;
    return text;
  }
  UwbLog read(const std::string& text, const std::string& name = "log.csv") {
    const auto p = (dir_ / name).string();
    std::ofstream(p) << text;
    return read_uwb_log(p, ps_);
  }

  std::filesystem::path dir_;
  SyntheticLogSpec spec_;
  ParameterSet ps_;
};

TEST_F(SyntheticLogTest, HasTheRecordingsProperties) {
  SyntheticLogSummary sum;
  const UwbLog log = read(generate(spec_, &sum));
  ASSERT_EQ(static_cast<long long>(log.rows.size()), sum.rows);
  EXPECT_EQ(sum.rows, 300);
  EXPECT_EQ(log.range_columns.size(), 36u);
  EXPECT_TRUE(log.columns.range_std);
  EXPECT_EQ(log.columns.truth, UwbLogColumns::Truth::world);
  EXPECT_FALSE(log.header.has_ekf) << "replayed with the recommended estimator";
  EXPECT_NEAR(log.rows[1].t - log.rows[0].t, 1.0, 1e-12);
  EXPECT_NEAR(log.rows[0].t, 0.5, 1e-12) << "a row is stamped at its window's middle";
  EXPECT_LE(sum.max_turn_rate, spec_.max_turn_rate + 1e-12);
  EXPECT_GE(sum.max_turn_rate, 0.95 * spec_.max_turn_rate) << "the robots turn at up to 80 deg/s";
  EXPECT_LT(sum.closest_distance, 0.7) << "an encounter brings them close";
  EXPECT_GT(sum.closest_distance, 2 * ps_.R) << "and they do not collide";

  // Residuals against the truth: the bias falls with distance, the errors correlate across pairs.
  const TagLayout layout = ps_.layout_for(0);
  RunningStats near, far, far_model, lateral;
  double cross = 0.0, cross_n = 0.0, sq = 0.0, sq_n = 0.0;
  for (std::size_t r = 0; r + 1 < log.rows.size(); ++r) {
    const UwbLogRow& row = log.rows[r];
    ASSERT_TRUE(row.truth);
    const RangeVector d = ranges(*row.truth, layout);
    double s = 0.0, s2 = 0.0;
    for (Eigen::Index k = 0; k < d.size(); ++k) {
      const double res = row.ranges(k) - d(k);
      if (d(k) >= 0.5 && d(k) <= 1.0) near.add(res);
      // The generator's b(d), without the pair offsets.
      const double b = d(k) <= 1.0 ? -0.26 : d(k) >= 5.0 ? -0.09 : -0.26 + (d(k) - 1.0) / 4.0 * 0.17;
      if (d(k) >= 3.5) {
        far.add(res);
        far_model.add(b);
      }
      s += res - b;
      s2 += (res - b) * (res - b);
    }
    const auto m = static_cast<double>(d.size());
    cross += s * s - s2;
    cross_n += m * (m - 1);
    sq += s2;
    sq_n += m;
    lateral.add(row.u1.v.y());
  }
  ASSERT_GT(near.count(), 100);
  ASSERT_GT(far.count(), 100);
  EXPECT_NEAR(near.mean(), -0.26, 0.04);
  EXPECT_NEAR(far.mean(), far_model.mean(), 0.04);
  EXPECT_GT(far.mean(), near.mean() + 0.08) << "the bias falls in magnitude with distance";
  const double correlation = (cross / cross_n) / (sq / sq_n);
  EXPECT_GT(correlation, 0.25);
  EXPECT_LT(correlation, 0.55);
  EXPECT_LT(lateral.rms(), 0.05) << "differential drive: the lateral odometry is noise";

  // The seed decides every number.
  EXPECT_EQ(generate(spec_), generate(spec_));
  SyntheticLogSpec other = spec_;
  other.seed += 1;
  EXPECT_NE(generate(other), generate(spec_));
}

TEST_F(SyntheticLogTest, AffineBiasAndNoiseCalibrationHoldOutOfSample) {
  const UwbLog log = read(generate(spec_));
  ReplayOptions o;
  o.ekf = recommended_log_estimator();
  const ReplayResult raw = replay_log(log, ps_, o);
  o.calib_t0 = 0.0;
  o.calib_t1 = 100.0;
  o.calibrate_bias = BiasCalibration::constant;
  const ReplayResult constant = replay_log(log, ps_, o);
  o.calibrate_bias = BiasCalibration::affine;
  const ReplayResult affine = replay_log(log, ps_, o);
  o.calibrate_noise = true;
  const ReplayResult noise = replay_log(log, ps_, o);
  ASSERT_TRUE(affine.report.calibrated);
  EXPECT_EQ(affine.report.in_sample.rows + affine.report.out_of_sample.rows, affine.report.truth_rows);
  EXPECT_EQ(affine.report.in_sample.rows, 100);
  // Out of sample, the affine model leaves smaller residuals than the constant one, and both than none.
  double rms_none = 0.0, rms_constant = 0.0, rms_affine = 0.0;
  for (std::size_t k = 0; k < affine.report.pairs.size(); ++k) {
    rms_none += affine.report.pairs[k].out_of_sample.rms_before;
    rms_constant += constant.report.pairs[k].out_of_sample.rms_after;
    rms_affine += affine.report.pairs[k].out_of_sample.rms_after;
    EXPECT_GT(affine.report.pairs[k].bias_slope, 0.0) << "the bias (negative) shrinks with distance";
  }
  EXPECT_LT(rms_affine, rms_constant);
  EXPECT_LT(rms_constant, rms_none);
  EXPECT_LT(affine.report.out_of_sample.position_rmse, 0.6 * raw.report.position_rmse);
  // The bias pulls the estimate inward at the closest approach; the model corrects it.
  EXPECT_LT(raw.report.closest_estimated, raw.report.closest_true - 0.1);
  EXPECT_NEAR(affine.report.closest_estimated, affine.report.closest_true, 0.1);
  // The common-mode variance found is the generator's ρσ² = 0.4 · 0.08², and the NEES comes down to
  // near its band out of sample (from far above it without the term).
  EXPECT_NEAR(noise.report.common_mode_variance, spec_.correlation * spec_.error_sigma * spec_.error_sigma, 0.0015);
  EXPECT_GT(affine.report.out_of_sample.nees_mean, 3.0 * affine.report.out_of_sample.nees_band_hi);
  EXPECT_LT(noise.report.out_of_sample.nees_mean, 2.0 * noise.report.out_of_sample.nees_band_hi);
  EXPECT_LT(noise.report.in_sample.nees_mean, 2.0 * noise.report.in_sample.nees_band_hi);
}

// The failure mode of the issue: the thesis's Euler form at 1 Hz rows with a 3-sigma gate rejects
// most ranges and diverges without a word. The detector warns; re-initialising from the ranges recovers.
TEST_F(SyntheticLogTest, GateLockOutIsDetectedAndRecovered) {
  const UwbLog log = read(generate(spec_));
  ReplayOptions o;  // the thesis's estimator
  o.gate_sigma = 3.0;
  o.lockout_recovery = LockoutRecovery::none;
  const ReplayResult stuck = replay_log(log, ps_, o);
  ASSERT_FALSE(stuck.report.lockouts.empty());
  EXPECT_GT(stuck.report.lockouts.front().rejected_fraction, o.lockout_fraction);
  EXPECT_GT(stuck.report.error_p95, 10.0) << "diverged";
  o.lockout_recovery = LockoutRecovery::reinit;
  const ReplayResult recovered = replay_log(log, ps_, o);
  ASSERT_FALSE(recovered.report.lockouts.empty());
  for (const LockoutEvent& e : recovered.report.lockouts) EXPECT_LT(e.error_after, 1.0) << "at t = " << e.t;
  EXPECT_LT(recovered.report.error_p50, 1.0);
  EXPECT_LT(recovered.report.error_p95, 0.5 * stuck.report.error_p95);
  // With a consistent estimator the gate does not lock out.
  o.ekf = recommended_log_estimator();
  o.calibrate_bias = BiasCalibration::affine;
  o.calibrate_noise = true;
  EXPECT_TRUE(replay_log(log, ps_, o).report.lockouts.empty());
}

TEST_F(SyntheticLogTest, RangeFixFindsThePoseFromOneRow) {
  const TagLayout layout = ps_.layout_for(0);
  for (const RelState& x : {RelState(2.0, -1.0, 0.7), RelState(-0.4, 0.5, -2.9), RelState(5.0, 4.0, 3.1)}) {
    const RangeVector d = ranges(x, layout);
    const auto fix = relative_state_from_ranges(d, RangeMask::Constant(d.size(), true), layout, RangeBias::none());
    ASSERT_TRUE(fix);
    EXPECT_LT((fix->head<2>() - x.head<2>()).norm(), 1e-6);
    EXPECT_LT(std::abs(wrap_angle((*fix)(2) - x(2))), 1e-6);
  }
}

TEST_F(SyntheticLogTest, BurnInAndCalibrationWindowAreChecked) {
  const UwbLog log = read(generate(spec_));
  ReplayOptions o;
  o.ekf = recommended_log_estimator();
  o.burn_in = 30.0;
  const ReplayResult r = replay_log(log, ps_, o);
  EXPECT_EQ(r.report.burn_in_rows, 30);
  EXPECT_EQ(r.report.truth_rows, 270);
  for (const auto& s : r.steps) EXPECT_EQ(s.in_statistics, s.t - r.steps.front().t >= 30.0);
  o.calibrate_bias = BiasCalibration::constant;
  o.calib_t0 = 400.0;
  o.calib_t1 = 500.0;
  try {
    replay_log(log, ps_, o);
    ADD_FAILURE() << "no error for a window outside the log";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "--calibrate-bias");
    EXPECT_NE(std::string(e.what()).find("span 0.5 to 299.5 s"), std::string::npos) << e.what();
  }
}

/// A simulated run's log, read back through a scratch file of its own (`tag` names it).
UwbLog log_of_run(const Scenario& sc, const RunResult& run, const std::string& tag) {
  const auto path =
      std::filesystem::temp_directory_path() /
      ("relsafe_" + tag + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".csv");
  std::ofstream(path) << uwb_log_of_run(sc, run, "");
  UwbLog log = read_uwb_log(path.string(), sc.params);
  std::filesystem::remove(path);
  return log;
}

// Robot 2's view of a noise-free simulated run's log reproduces the simulator's robot-2 estimates.
TEST(ReplayViews, RobotTwosViewReproducesItsEstimates) {
  Scenario sc = load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"), {{}, "prop2", ""}).front();
  sc.params.range_noise = NoiseModel::none();
  sc.noise.velocity_linear = sc.noise.velocity_angular = NoiseModel::none();
  sc.estimator.ekf.prediction = EkfPrediction::exact_se2;
  sc.estimator.ekf.noise_density = {{{1e-4, 2e-4}, {3e-3, 4e-3}}};
  sc.estimator.ekf.process_noise = ProcessNoise::continuous;
  const RunResult run = simulate_run(sc, 5, true);
  const UwbLog log = log_of_run(sc, run, "view2");
  ReplayOptions o;
  apply_estimator_spec(log.header.ekf, 4, o.ekf, o.P0);
  o.view = 2;
  // Robot 1's prior whose inverse is robot 2's prior in the run: x₁₂ = [−R(ψ₂₁)ᵀ p₂₁; −ψ₂₁].
  const RelState x = run.initial_estimate[1];
  o.init = RelState::Zero();
  o.init->head<2>() = -(rotation(x(2)).transpose() * x.head<2>());
  (*o.init)(2) = -x(2);
  const ReplayResult r = replay_log(log, sc.params, o);
  ASSERT_EQ(r.steps.size(), run.steps.size());
  double worst = 0.0, moved = 0.0;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    worst = std::max(worst, (r.steps[k].x_hat - run.steps[k].rel_hat[1]).cwiseAbs().maxCoeff());
    moved = std::max(moved, (r.steps[k].x_hat - r.steps[0].x_hat).norm());
  }
  EXPECT_LE(worst, 1e-8);
  EXPECT_GT(moved, 1.0);
  EXPECT_EQ(r.report.view, 2);
  // Robot 2's second pair (its tag 2, robot 1's tag 1) is the log's range_1_4.
  EXPECT_EQ(r.report.pairs[1].name, "range_1_4");
  // Robot 1's view of the same log is robot 1's estimates.
  o.view = 1;
  o.init = run.initial_estimate[0];
  const ReplayResult r1 = replay_log(log, sc.params, o);
  EXPECT_LE((r1.steps.back().x_hat - run.steps.back().rel_hat[0]).cwiseAbs().maxCoeff(), 1e-8);
}

// The twin-aware estimator over a two-tag (collinear) layout: a prior at the mirror twin puts the plain
// EKF in the wrong basin, and the count says so; the bank's output is counted the same way.
TEST(ReplayViews, WrongBasinStepsAreCounted) {
  Scenario sc = load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"), {{}, "prop2", ""}).front();
  const RunResult run = simulate_run(sc, 11, true);
  const UwbLog log = log_of_run(sc, run, "twin");
  ReplayOptions o;
  apply_estimator_spec(log.header.ekf, 4, o.ekf, o.P0);
  const TwinStructure ts = twin_structure(sc.params.layout_for(0));
  ASSERT_TRUE(ts.exists());
  o.init = mirror_twin(run.steps.front().rel_true[0], ts);
  const ReplayResult ekf = replay_log(log, sc.params, o);
  o.estimator = EstimatorKind::twin_ekf;
  const ReplayResult twin = replay_log(log, sc.params, o);
  for (const ReplayResult* r : {&ekf, &twin}) {
    EXPECT_TRUE(r->report.layout_has_twin);
    int counted = 0;
    for (const auto& s : r->steps) counted += s.in_statistics && s.wrong_basin;
    EXPECT_EQ(counted, r->report.wrong_basin_steps);
  }
  EXPECT_GT(ekf.report.wrong_basin_steps, 0);
}

}  // namespace
}  // namespace relsafe
