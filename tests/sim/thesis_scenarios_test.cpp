// Scenario-level regression tests: the thesis's qualitative simulation results (§4.4, §5.2),
// reproduced over many seeds from the bundled scenario files, plus campaign determinism.
// The seeds used here differ from the files' own seeds, so the files were not tuned to these tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/sim/statistics.hpp"
#include "relsafe/testing/bundled.hpp"
#include "relsafe/testing/campaign.hpp"

namespace relsafe {
namespace {

Scenario variant(const std::vector<Scenario>& all, const std::string& name) {
  for (const auto& s : all)
    if (s.variant == name) return s;
  ADD_FAILURE() << "no variant " << name;
  return all.front();
}

TEST(BundledExamples, EveryScenarioLoads) {
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(testing::example_path("scenarios"))) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW({
      const auto v = load_scenario(e.path().string());
      EXPECT_FALSE(v.empty());
    });
    ++count;
  }
  EXPECT_GE(count, 5);
  for (const auto& e : std::filesystem::directory_iterator(testing::example_path("params"))) {
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(load_parameter_set(e.path().string()));
  }
}

// §4.4.2, Fig. 4.3: "the safe set cannot be preserved for Corollary 1" while Proposition 2 keeps it,
// and the robots reach their goals under both constraints (Fig. 4.2).
TEST(Thesis442, Corollary1LosesTheSafeSetProposition2KeepsIt) {
  const auto all = load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"));
  const testing::CollectedCampaign cor1 = testing::collect_campaign(variant(all, "cor1"), 30, 9001);
  const testing::CollectedCampaign prop2 = testing::collect_campaign(variant(all, "prop2"), 30, 9001);
  EXPECT_GE(cor1.totals.runs_with_collision, 27) << "Corollary 1 should lose the safe set in (nearly) every run";
  EXPECT_LT(cor1.totals.min_distance, 1.0);
  EXPECT_EQ(prop2.totals.runs_with_collision, 0);
  EXPECT_GT(prop2.totals.min_distance, 1.0);
  EXPECT_EQ(cor1.totals.runs_reached_goal, 30);
  EXPECT_EQ(prop2.totals.runs_reached_goal, 30);
  EXPECT_GT(prop2.totals.mean_min_distance, cor1.totals.mean_min_distance + 0.3) << "Prop 2 keeps a margin";
}

// §4.4.1, Fig. 4.1: with the DEKF and beta = 0.5, Corollary 1 keeps the desired distance (noiseless).
TEST(Thesis441, DekfWithBetaHalfKeepsTheDistance) {
  const auto all = load_scenario(testing::example_path("scenarios/s441_dekf_beta.yaml"));
  const RunResult r = simulate_run(variant(all, "beta0.5"), 1, false);
  EXPECT_EQ(r.summary.collision_steps, 0);
  EXPECT_GT(r.summary.min_distance, 1.0 - 1e-3);
  EXPECT_TRUE(r.summary.reached_goal);
}

// §4.4.1, Fig. 4.1, in the in-line geometry (headings -pi/2 and pi/2: all four tags on the approach line, the
// rank-deficient layout of docs/observability.md): beta = 0 loses the desired distance, beta = 0.5 keeps it,
// and the difference is the estimate near the other robot (docs/scenarios.md, "Which geometry").
double near_error(const RunResult& r) {
  return std::max(r.summary.estimation[0].near_max, r.summary.estimation[1].near_max);
}

TEST(Thesis441, InLineTagsBetaZeroLosesTheDistanceBetaHalfKeepsIt) {
  const auto all = load_scenario(testing::example_path("scenarios/s441_dekf_beta_inline.yaml"));
  const RunResult beta0 = simulate_run(variant(all, "beta0"), 1, false);
  const RunResult beta_half = simulate_run(variant(all, "beta0.5"), 1, false);
  // beta = 0 comes millimetres inside 2R for many steps; beta = 0.5 keeps 2R to within 0.1 mm (a few steps at
  // tens of micrometres below it: the filter's boundary, reached with an essentially exact estimate).
  EXPECT_LT(beta0.summary.min_distance, 1.0 - 2e-3) << "beta = 0 should lose the desired distance 2R";
  EXPECT_GE(beta0.summary.collision_steps, 10);
  EXPECT_GT(beta_half.summary.min_distance, 1.0 - 1e-4);
  EXPECT_LT(beta_half.summary.collision_steps, beta0.summary.collision_steps / 2);
  EXPECT_TRUE(beta_half.summary.reached_goal);
  EXPECT_GT(near_error(beta0), 5.0 * near_error(beta_half)) << "the estimate near the other robot makes the difference";
  // The across geometry (headings 0 and pi) keeps the distance with either beta: the layout is what matters.
  const auto across = load_scenario(testing::example_path("scenarios/s441_dekf_beta.yaml"));
  EXPECT_EQ(simulate_run(variant(across, "beta0"), 1, false).summary.collision_steps, 0);
}

// §5.2, Fig. 5.1: PrCBF (eta = 0.5) over a 100-run Monte Carlo. The thesis reports no collision in
// 100 runs; we reproduce that at some seeds but not all (1 of 100 runs at the file's seed 52, with a
// closest approach of 0.958 m < 2R), so the test asserts the reproducible part: collisions are rare
// under PrCBF while Corollary 1, in the same noise, collides in nearly every run.
TEST(Thesis52, PrcbfMonteCarloRarelyCollidesWhereCorollary1Fails) {
  const auto all = load_scenario(testing::example_path("scenarios/s52_prcbf_montecarlo.yaml"));
  Scenario prcbf = all.front();
  ASSERT_EQ(prcbf.filter.family, Family::thm6);
  const testing::CollectedCampaign pr = testing::collect_campaign(prcbf, 100, 5200);
  Scenario cor1 = prcbf;
  cor1.filter.family = Family::cor1;
  const testing::CollectedCampaign c1 = testing::collect_campaign(cor1, 100, 5200);
  EXPECT_LE(pr.totals.runs_with_collision, 2);
  EXPECT_GE(c1.totals.runs_with_collision, 90);
  EXPECT_GT(pr.totals.mean_min_distance, 1.2);
}

TEST(Campaign, SameSeedSameNumbersWhateverTheThreadCount) {
  const auto all = load_scenario(testing::example_path("scenarios/s443_disturbance.yaml"));
  const Scenario sc = variant(all, "prop2");
  const testing::CollectedCampaign a = testing::collect_campaign(sc, 8, 77, 1);
  const testing::CollectedCampaign b = testing::collect_campaign(sc, 8, 77, 2);
  const testing::CollectedCampaign c = testing::collect_campaign(sc, 8, 78, 2);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  bool any_difference_with_other_seed = false;
  for (std::size_t k = 0; k < a.runs.size(); ++k) {
    const RunSummary &x = a.runs[k].summary, &y = b.runs[k].summary;
    EXPECT_EQ(x.seed, y.seed);
    EXPECT_EQ(x.min_distance, y.min_distance);  // bitwise: no tolerance
    EXPECT_EQ(x.collision_steps, y.collision_steps);
    EXPECT_EQ(x.estimation[0].rms, y.estimation[0].rms);
    EXPECT_EQ(x.estimation[1].nees_mean, y.estimation[1].nees_mean);
    any_difference_with_other_seed |= c.runs[k].summary.min_distance != x.min_distance;
  }
  EXPECT_TRUE(any_difference_with_other_seed);
}

TEST(Campaign, RecordedTimeSeriesMatchesSummary) {
  const auto all = load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"));
  const Scenario sc = variant(all, "cor1");
  const RunResult r = simulate_run(sc, 123, true);
  ASSERT_EQ(static_cast<int>(r.steps.size()), r.summary.steps + 1);
  double dmin = 1e300;
  int collisions = 0, infeasible = 0;
  for (const auto& s : r.steps) {
    dmin = std::min(dmin, s.distance);
    collisions += s.distance < 2 * sc.params.R;
    infeasible += s.infeasible[0] + s.infeasible[1];
    for (int i = 0; i < 2; ++i) {
      EXPECT_TRUE(sc.params.limits.v.contains(s.v[i])) << "applied input outside U_ad at t = " << s.t;
      EXPECT_TRUE(std::isfinite(s.constraint_value[i]));
      if (s.active[i] && !s.infeasible[i]) {
        EXPECT_LE(s.constraint_value[i], 1e-9) << "filter output violates its constraint";
      }
    }
  }
  EXPECT_EQ(dmin, r.summary.min_distance);
  EXPECT_EQ(collisions, r.summary.collision_steps);
  EXPECT_EQ(infeasible, r.summary.infeasible_steps);
}

// Infeasibility is counted and handled, never a NaN: Prop 1 with a large error bound asks for more
// than the box can give near the other robot.
TEST(Campaign, InfeasibleStepsAreCountedAndInputsStayAdmissible) {
  auto all = load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"),
                           {{"params.safety.gamma=[2.0,2.0]"}, "prop1", ""});
  ASSERT_EQ(all.size(), 1u);
  const RunResult r = simulate_run(all.front(), 5, true);
  EXPECT_GT(r.summary.infeasible_steps, 0);
  for (const auto& s : r.steps)
    for (int i = 0; i < 2; ++i) {
      EXPECT_TRUE(s.v[i].allFinite());
      EXPECT_TRUE(all.front().params.limits.v.contains(s.v[i]));
    }
}

// A StepSink sees exactly the steps a recorded run keeps, in order, the last one marked final.
TEST(Campaign, StreamedStepsAreTheRecordedSteps) {
  const auto all = load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"));
  const Scenario sc = variant(all, "prop2");
  struct Sink final : StepSink {
    int begun = 0, finals = 0;
    std::array<RelState, 2> x0{};
    std::vector<StepRecord> steps;
    void begin(const std::array<RelState, 2>& x) override {
      ++begun;
      x0 = x;
    }
    void step(const StepRecord& r, bool final) override {
      EXPECT_EQ(finals, 0) << "no step after the final one";
      finals += final;
      steps.push_back(r);
    }
  } sink;
  const RunResult streamed = simulate_run(sc, 321, &sink);
  const RunResult recorded = simulate_run(sc, 321, true);
  EXPECT_TRUE(streamed.steps.empty());
  EXPECT_EQ(sink.begun, 1);
  EXPECT_EQ(sink.finals, 1);
  EXPECT_EQ(sink.x0[0], recorded.initial_estimate[0]);
  ASSERT_EQ(sink.steps.size(), recorded.steps.size());
  for (std::size_t k = 0; k < sink.steps.size(); ++k) {
    EXPECT_EQ(sink.steps[k].t, recorded.steps[k].t);
    EXPECT_EQ(sink.steps[k].rel_hat[1], recorded.steps[k].rel_hat[1]);
    EXPECT_EQ(sink.steps[k].v[0], recorded.steps[k].v[0]);
    EXPECT_EQ(sink.steps[k].nees[1], recorded.steps[k].nees[1]);
  }
  EXPECT_EQ(streamed.summary.min_distance, recorded.summary.min_distance);
  EXPECT_EQ(streamed.summary.estimation[1].p95, recorded.summary.estimation[1].p95);
}

// Runs finish out of order on several threads; the campaign folds them in run order through a buffer
// of `reorder_window` runs, so its sums are the same bits for 1 and 2 threads even when the campaign
// is much larger than the buffer. The per-step ANEES is the mean of the recorded runs' NEES.
TEST(Campaign, FoldsInRunOrderThroughASmallBuffer) {
  const auto all = load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"),
                                 {{"simulation.duration=20"}, "", "cor1"});
  const Scenario& sc = all.front();
  CampaignOptions o;
  o.runs = 24;
  o.seed = 4242;
  o.reorder_window = 2;
  o.threads = 1;
  const testing::CollectedCampaign a = testing::collect_campaign(sc, o);
  o.threads = 2;
  const testing::CollectedCampaign b = testing::collect_campaign(sc, o);
  o.reorder_window = 0;
  const testing::CollectedCampaign c = testing::collect_campaign(sc, o);
  for (const auto* x : {&b, &c}) {
    ASSERT_EQ(x->runs.size(), a.runs.size());
    for (std::size_t k = 0; k < a.runs.size(); ++k) EXPECT_EQ(x->runs[k].summary.seed, a.runs[k].summary.seed);
    EXPECT_EQ(x->totals.mean_min_distance, a.totals.mean_min_distance);  // bitwise
    EXPECT_EQ(x->totals.mean_p95_pos_error, a.totals.mean_p95_pos_error);
    EXPECT_EQ(x->totals.mean_nees, a.totals.mean_nees);
    EXPECT_EQ(x->totals.nees.mean, a.totals.nees.mean);
    EXPECT_EQ(x->totals.nees.median, a.totals.nees.median);
    EXPECT_EQ(x->totals.moments.C, a.totals.moments.C);
    EXPECT_EQ(x->anees, a.anees);
  }
  // The ANEES and the NEES mean by their definitions, from recorded runs.
  std::vector<double> anees;
  double sum = 0.0;
  std::vector<double> values;
  for (int k = 0; k < o.runs; ++k) {
    const RunResult r = simulate_run(sc, run_seed(o.seed, static_cast<std::uint64_t>(k)), true);
    anees.resize(r.steps.size(), 0.0);
    for (int i = 0; i < 2; ++i)
      for (std::size_t j = 0; j < r.steps.size(); ++j) {
        anees[j] += r.steps[j].nees[i];
        sum += r.steps[j].nees[i];
        values.push_back(r.steps[j].nees[i]);
      }
  }
  for (double& x : anees) x /= 2 * o.runs;
  EXPECT_EQ(a.anees, anees);
  EXPECT_EQ(a.totals.nees.mean, sum / static_cast<double>(values.size()));
  EXPECT_EQ(a.totals.nees.median, quantile(values, 0.5));
}

// A failing sink (e.g. a full disk) ends the campaign with its exception, on any thread.
TEST(Campaign, ASinkFailureIsRethrown) {
  const auto all = load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"),
                                 {{"simulation.duration=10"}, "", "cor1"});
  struct Failing final : StepSink {
    void step(const StepRecord& r, bool) override {
      if (r.t > 5.0) throw std::runtime_error("disk full");
    }
  };
  CampaignOptions o;
  o.runs = 12;
  o.threads = 2;
  o.step_sink = [](int k) -> std::unique_ptr<StepSink> {
    if (k == 7) return std::make_unique<Failing>();
    return nullptr;
  };
  EXPECT_THROW(run_campaign(all.front(), o), std::runtime_error);
}

// Theorem 4 with the true state (centralized reference) keeps the safe set.
TEST(Campaign, CentralizedReferenceIsSafe) {
  const auto all = load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"), {{}, "centralized", ""});
  const testing::CollectedCampaign r = testing::collect_campaign(all.front(), 10, 31);
  EXPECT_EQ(r.totals.runs_with_collision, 0);
  EXPECT_GT(r.totals.min_distance, 1.0 - 0.02);
}

}  // namespace
}  // namespace relsafe
