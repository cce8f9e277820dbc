// The twin-aware estimator in closed loop (examples/scenarios/s442_twin_vs_ekf.yaml, s52_twin_vs_ekf.yaml):
// a planted wrong-basin start defeats the plain EKF and is detected and recovered by twin_ekf; the
// wrong-basin counts, NEES statistics and the moment calibration are consistent with their definitions.
// Seeds differ from the files' own.
#include <gtest/gtest.h>

#include "relsafe/sim/input_error.hpp"
#include "relsafe/core/mirror_twin.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/testing/bundled.hpp"
#include "relsafe/testing/campaign.hpp"

namespace relsafe {
namespace {

Scenario variant(const std::string& file, const std::string& name) {
  for (const auto& s : load_scenario(testing::example_path(file)))
    if (s.variant == name) return s;
  ADD_FAILURE() << "no variant " << name;
  return {};
}

TEST(TwinScenario, FilesLoadWithTheirEstimators) {
  const auto all = load_scenario(testing::example_path("scenarios/s52_twin_vs_ekf.yaml"));
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].estimator.kind, EstimatorKind::ekf);
  EXPECT_EQ(all[1].estimator.kind, EstimatorKind::twin_ekf);
  EXPECT_EQ(all[2].estimator.init, InitialEstimate::twin);
  EXPECT_EQ(all[3].estimator.kind, EstimatorKind::twin_ekf);
  EXPECT_EQ(all[3].estimator.init, InitialEstimate::twin);
  ScenarioLoadOptions bad;
  bad.overrides = {"estimator.init.kind=twin", "params.sensors.tags1=[[0.2,0],[-0.2,0],[0,0.2]]"};
  EXPECT_THROW(load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"), bad), InputError)
      << "a planted twin start needs a layout with a twin";
}

// §4.4.2, Prop 2, planted wrong-basin start: the plain EKF believes the other robot is behind it, drives
// into it and collides in (nearly) every run; twin_ekf detects the mirror from the motion, switches and
// keeps Prop 2's safety.
TEST(TwinScenario, PlantedWrongBasinStartIsDetectedAndRecovered) {
  const Scenario plain = variant("scenarios/s442_twin_vs_ekf.yaml", "ekf_planted");
  Scenario twin = variant("scenarios/s442_twin_vs_ekf.yaml", "twin_planted");
  twin.estimator.twin.prior_twin_weight = 0.01;  // the bank trusts the planted (wrong) prior: it must be overturned
  const testing::CollectedCampaign a = testing::collect_campaign(plain, 12, 4401);
  const testing::CollectedCampaign b = testing::collect_campaign(twin, 12, 4401);
  EXPECT_GE(a.totals.runs_with_collision, 10);
  EXPECT_EQ(b.totals.runs_with_collision, 0);
  EXPECT_GT(b.totals.min_distance, 1.0);
  // 8x, not 10x: until release (TwinEkfConfig::release_updates) the members run independently, which
  // costs a few wrong-basin output steps after the switch (measured 1178 vs 128 on these seeds).
  EXPECT_GE(a.totals.wrong_basin_steps, 8 * b.totals.wrong_basin_steps);
  for (const auto& r : b.runs) {
    EXPECT_GE(r.summary.twin_switches, 2) << "both robots must switch away from the planted basin";
    EXPECT_EQ(r.summary.first_wrong_basin_time, 0.0) << "the start is in the wrong basin";
  }
  // Recovered early: within the first 10 s (40 steps) for each robot, long before the robots meet (~10 s
  // after which the filter is active).
  const RunResult r = simulate_run(twin, run_seed(4401, 0), true);
  const TwinStructure ts = twin_structure(twin.params.layout_for(0));
  int last_wrong = -1;
  for (std::size_t k = 0; k < r.steps.size() && r.steps[k].t < 20.0; ++k)
    if (r.steps[k].wrong_basin[0] || r.steps[k].wrong_basin[1]) last_wrong = static_cast<int>(k);
  EXPECT_GE(last_wrong, 0);
  EXPECT_LT(last_wrong, 40);
  EXPECT_TRUE(ts.exists());
}

// With a normal start the twin bank costs little on §4.4.2: no collision, wrong-basin steps of the same order.
TEST(TwinScenario, NormalStartMatchesThePlainEkfOnProp2) {
  const testing::CollectedCampaign a =
      testing::collect_campaign(variant("scenarios/s442_twin_vs_ekf.yaml", "ekf"), 12, 4402);
  const testing::CollectedCampaign b =
      testing::collect_campaign(variant("scenarios/s442_twin_vs_ekf.yaml", "twin_ekf"), 12, 4402);
  EXPECT_EQ(a.totals.runs_with_collision, 0);
  EXPECT_EQ(b.totals.runs_with_collision, 0);
  EXPECT_LE(b.totals.wrong_basin_steps, 3 * a.totals.wrong_basin_steps + 50);
}

// §5.2 with the thesis's mis-tuned EKF (V 50x, Q 20x too small), normal start: the bare weight rule
// (no tempering warm-up, release on the weight alone) lets the bank settle on the wrong hypothesis in
// the first second and drop the twin's constraint; on these 60 seeded runs it collides more often
// than the plain EKF. The default (tempering warm-up, release after 30 counted updates) does not.
TEST(TwinScenario, ConfidentWrongBasinDoesNotDropTheTwinConstraint) {
  const Scenario plain = variant("scenarios/s52_twin_vs_ekf.yaml", "ekf");
  const Scenario twin = variant("scenarios/s52_twin_vs_ekf.yaml", "twin_ekf");
  Scenario bare = twin;
  bare.estimator.twin.nis_warmup = false;
  bare.estimator.twin.release_updates = 0;
  const testing::CollectedCampaign p = testing::collect_campaign(plain, 60, 52);
  const testing::CollectedCampaign b = testing::collect_campaign(bare, 60, 52);
  const testing::CollectedCampaign t = testing::collect_campaign(twin, 60, 52);
  EXPECT_GE(b.totals.runs_with_collision, p.totals.runs_with_collision + 1) << "the regression this test guards";
  EXPECT_LE(t.totals.runs_with_collision, p.totals.runs_with_collision);
  EXPECT_LT(t.totals.infeasible_steps, b.totals.infeasible_steps) << "kept constraints must not make it useless";
  EXPECT_GT(t.totals.mean_min_distance, 1.4);
  // Run 48 of seed 52: the bare bank is confidently wrong near the other robot; the default one keeps
  // both hypotheses constrained through the approach.
  const RunSummary& rb = b.runs[48].summary;
  const RunSummary& rt = t.runs[48].summary;
  EXPECT_GT(rb.collision_steps, 0);
  EXPECT_EQ(rt.collision_steps, 0);
  EXPECT_GT(rt.unresolved_steps, 0);
}

TEST(TwinScenario, CountsFollowTheirDefinitions) {
  const Scenario sc = variant("scenarios/s442_twin_vs_ekf.yaml", "ekf_planted");
  const RunResult r = simulate_run(sc, 99, true);
  const TwinStructure ts = twin_structure(sc.params.layout_for(0));
  std::vector<int> wrong(2, 0);  // RunSummary::wrong_basin_steps has one entry per robot
  int checked = 0, true_viol = 0, c1_viol = 0;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    const StepRecord& st = r.steps[k];
    for (int i = 0; i < 2; ++i) {
      const TwinStructure tsi = twin_structure(sc.params.layout_for(i));
      EXPECT_EQ(st.wrong_basin[i], in_wrong_basin(st.rel_hat[i].head<2>(), st.rel_true[i], tsi));
      wrong[i] += st.wrong_basin[i] ? 1 : 0;
      if (k + 1 == r.steps.size() || !st.active[i] || st.infeasible[i]) continue;
      ++checked;
      // C1 ⇒ the true constraint (Prop 2's argument): a true violation is always a C̄₁ step.
      if (st.true_constraint_value[i] > 1e-12) {
        EXPECT_GT(st.c1_value[i], 0.0);
      }
      true_viol += st.true_constraint_value[i] > 0.0 ? 1 : 0;
      c1_viol += st.c1_value[i] > 0.0 ? 1 : 0;
    }
  }
  EXPECT_EQ(wrong, r.summary.wrong_basin_steps);
  EXPECT_EQ(checked, r.summary.checked_steps);
  EXPECT_EQ(true_viol, r.summary.true_violation_steps);
  EXPECT_EQ(c1_viol, r.summary.c1_violation_steps);
  EXPECT_GT(r.summary.wrong_basin_steps[0], 30) << "the planted start stays wrong until the robots meet";
  EXPECT_TRUE(ts.exists());
}

TEST(TwinScenario, SameNumbersWhateverTheThreadCount) {
  const Scenario sc = variant("scenarios/s52_twin_vs_ekf.yaml", "twin_ekf");
  const testing::CollectedCampaign a = testing::collect_campaign(sc, 6, 5, 1);
  const testing::CollectedCampaign b = testing::collect_campaign(sc, 6, 5, 2);
  for (std::size_t k = 0; k < a.runs.size(); ++k) {
    EXPECT_EQ(a.runs[k].summary.min_distance, b.runs[k].summary.min_distance);
    EXPECT_EQ(a.runs[k].summary.wrong_basin_steps, b.runs[k].summary.wrong_basin_steps);
    EXPECT_EQ(a.runs[k].summary.twin_switches, b.runs[k].summary.twin_switches);
  }
  EXPECT_EQ(a.anees, b.anees);
  EXPECT_EQ(a.totals.nees.mean, b.totals.nees.mean);
}

// The plain EKF with the thesis tuning (V = 0.01 against a range variance of 0.083) is over-confident:
// its NEES sits far above the χ² band; with V matched to the noise it comes close to the band.
TEST(TwinScenario, ThesisTunedEkfIsOverconfidentMatchedOneIsNearConsistent) {
  Scenario sc = variant("scenarios/s442_twin_vs_ekf.yaml", "ekf");
  const testing::CollectedCampaign thesis = testing::collect_campaign(sc, 10, 4403);
  EXPECT_GT(thesis.totals.nees.mean, 3.0 * thesis.totals.nees.band_hi);
  EXPECT_GT(thesis.totals.nees.fraction_above_band, 0.9);
  sc.estimator.ekf.range_variance = 0.25 / 3.0;  // uniform ±0.5: w²/3
  sc.estimator.ekf.Q = (0.05 * 0.05 / 3.0) * Mat6::Identity();
  const testing::CollectedCampaign matched = testing::collect_campaign(sc, 10, 4403);
  EXPECT_LT(matched.totals.nees.mean, 4.0);
  EXPECT_GT(matched.totals.nees.mean, 1.0);
}

// Theorem 6 moments: the calibrated inflation κ makes the believed ΣΓ₁ equal the actual one, and
// evaluating with it (another seed) lowers the rate of the event C̄₁ of the proof. The workflow is the
// library's run_calibrated_campaign (what `relsafe consistency --calibrate` runs).
TEST(TwinScenario, MomentCalibrationMatchesTheBelievedGammaToTheActual) {
  Scenario sc = variant("scenarios/s52_twin_vs_ekf.yaml", "ekf");
  CampaignOptions eval;
  eval.runs = 16;
  eval.seed = 5202;
  int calls = 0;
  const CalibratedCampaign r =
      run_calibrated_campaign(sc, eval, CalibrationCampaign{16, 5201}, [&calls](CampaignStage, int, int) { ++calls; });
  EXPECT_EQ(calls, 3 * 16);
  ASSERT_TRUE(r.calibrated);
  const MomentSums& m = r.calibration_sums;
  ASSERT_GT(m.n, 100);
  const double kappa = calibrated_moment_inflation(m);
  EXPECT_EQ(r.kappa, kappa);
  EXPECT_GT(kappa, 2.0) << "the thesis-tuned EKF understates its error";
  const double s = std::sqrt(kappa);
  EXPECT_NEAR(m.A * kappa + m.B * s, m.C, 1e-9 * m.C);
  EXPECT_EQ(m.n, testing::collect_campaign(sc, 16, 5201).totals.moments.n)
      << "the calibration campaign has its own seed";
  // The calibrated evaluation is the evaluation campaign with moment_inflation = κ.
  Scenario calibrated = sc;
  calibrated.filter.moment_inflation = kappa;
  const testing::CollectedCampaign after = testing::collect_campaign(calibrated, 16, 5202);
  EXPECT_EQ(after.anees, r.after.anees);
  EXPECT_EQ(after.totals.c1_violation_steps, r.after.totals.c1_violation_steps);
  const CampaignSummary &b = r.before.totals, &a = r.after.totals;
  const double rb = static_cast<double>(b.c1_violation_steps) / b.checked_steps;
  const double ra = static_cast<double>(a.c1_violation_steps) / std::max(1, a.checked_steps);
  EXPECT_GT(rb, b.nominal_violation_rate) << "uncalibrated: C̄₁ more frequent than η/2";
  EXPECT_LT(ra, rb);
  EXPECT_EQ(calibrated_moment_inflation(MomentSums{}), 1.0);
  CampaignOptions two = eval;
  two.runs = 2;
  EXPECT_FALSE(run_calibrated_campaign(sc, two, std::nullopt).calibrated);
  EXPECT_THROW(run_calibrated_campaign(sc, eval, CalibrationCampaign{2, 5202}), std::invalid_argument);
}

}  // namespace
}  // namespace relsafe
