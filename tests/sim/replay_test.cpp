// Replay of UWB logs: round trip with the simulator, bias calibration, gating, missing ranges,
// irregular time steps, and the errors a bad log must give.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "relsafe/sim/input_error.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/sim/estimator_options.hpp"
#include "relsafe/sim/replay.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/sim/statistics.hpp"
#include "relsafe/sim/summary_json.hpp"
#include "relsafe/sim/uwb_log.hpp"
#include "relsafe/testing/bundled.hpp"

namespace relsafe {
namespace {

std::string fmt_double(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

class ReplayTest : public ::testing::Test {
 public:
  UwbLog log_of_public(const std::string& text) { return log_of(text); }

 protected:
  void SetUp() override {
    sc_ = load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"), {{}, "prop2", ""}).front();
    run_ = simulate_run(sc_, 4242, true);
    dir_ = std::filesystem::temp_directory_path() /
           ("relsafe_replay_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    auto p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  UwbLog log_of(const std::string& text) { return read_uwb_log(write("log.csv", text), sc_.params); }
  std::string sim_log() { return uwb_log_of_run(sc_, run_, ""); }

  /// Rewrites the data rows of a log: f(row index, cells) may change cells or return false to drop the row.
  template <class F>
  std::string edit_rows(const std::string& text, F f) {
    std::istringstream in(text);
    std::string line, out;
    int row = -1;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || row < 0) {
        if (!line.empty() && line[0] != '#') row = 0;
        out += line + "\n";
        continue;
      }
      std::vector<std::string> cells;
      std::stringstream ss(line);
      for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
      if (line.back() == ',') cells.push_back("");
      if (f(row++, cells)) {
        std::string joined;
        for (std::size_t i = 0; i < cells.size(); ++i) joined += (i ? "," : "") + cells[i];
        out += joined + "\n";
      }
    }
    return out;
  }

  ReplayOptions options_from(const UwbLog& log) const {
    ReplayOptions o;
    apply_estimator_spec(log.header.ekf, sc_.params.layout_for(0).num_ranges(), o.ekf, o.P0);
    return o;
  }

  Scenario sc_;
  RunResult run_;
  std::filesystem::path dir_;
};

TEST_F(ReplayTest, RoundTripReproducesTheSimulatorsEstimates) {
  const UwbLog log = log_of(sim_log());
  ASSERT_EQ(log.rows.size(), run_.steps.size());
  ASSERT_TRUE(log.header.init.has_value());
  const ReplayResult r = replay_log(log, sc_.params, options_from(log));
  ASSERT_EQ(r.steps.size(), run_.steps.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < r.steps.size(); ++k)
    worst = std::max(worst, (r.steps[k].x_hat - run_.steps[k].rel_hat[0]).cwiseAbs().maxCoeff());
  EXPECT_LE(worst, 1e-12) << "replay diverged from the simulator's own EKF";
  EXPECT_NEAR(r.report.error_max, run_.summary.estimation[0].max, 1e-12);
  // The same families, evaluated open loop from vref1: prop2 reproduces the applied input.
  ASSERT_EQ(r.report.families[2].family, Family::prop2);
  for (std::size_t k = 0; k + 1 < r.steps.size(); ++k)
    EXPECT_LE((r.steps[k].family[2].v - run_.steps[k].v[0]).norm(), 1e-12) << "step " << k;
}

// A family may be listed more than once, up to the fixed room of a kept step; one more is refused.
TEST_F(ReplayTest, FamiliesBeyondTheStepsRoomAreRefused) {
  const UwbLog log = log_of(sim_log());
  ReplayOptions o = options_from(log);
  o.families.assign(kMaxReplayFamilies, Family::cor1);
  o.families.back() = Family::prop2;
  const ReplayResult r = replay_log(log, sc_.params, o);
  ASSERT_EQ(r.steps.front().family.size(), kMaxReplayFamilies);
  const ReplayResult r5 = replay_log(log, sc_.params, options_from(log));
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    ASSERT_EQ(r.steps[k].family[0].v, r5.steps[k].family[0].v) << k;                       // cor1
    ASSERT_EQ(r.steps[k].family[kMaxReplayFamilies - 1].v, r5.steps[k].family[2].v) << k;  // prop2
  }
  o.families.push_back(Family::thm6);
  try {
    replay_log(log, sc_.params, o);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--families"), std::string::npos) << e.what();
  }
}

TEST_F(ReplayTest, BiasCalibrationRecoversAPlantedBias) {
  const double planted[4] = {0.30, -0.20, 0.0, 0.45};
  const std::string text = edit_rows(sim_log(), [&](int, std::vector<std::string>& c) {
    for (int k = 0; k < 4; ++k) c[1 + k] = fmt_double(std::stod(c[1 + k]) + planted[k]);
    return true;
  });
  const UwbLog log = log_of(text);
  ReplayOptions o = options_from(log);
  o.calibrate_bias = BiasCalibration::constant;
  o.calib_t0 = 0.0;
  o.calib_t1 = 75.0;  // half the run
  const ReplayResult r = replay_log(log, sc_.params, o);
  // Uniform ±0.5 noise: σ = 0.289; 301 samples → standard error 0.017. Allow 4 standard errors.
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(r.report.pairs[static_cast<std::size_t>(k)].bias, planted[k], 0.07) << "pair " << k;
    EXPECT_EQ(r.report.pairs[static_cast<std::size_t>(k)].bias_samples, 301);
  }
  // Without calibration the biased log gives a worse estimate.
  const ReplayResult raw = replay_log(log, sc_.params, options_from(log));
  EXPECT_GT(raw.report.position_rmse, r.report.position_rmse);
}

TEST_F(ReplayTest, GatingDropsPlantedOutliers) {
  Rng rng(99);
  std::vector<int> outlier_rows;
  const std::string text = edit_rows(sim_log(), [&](int row, std::vector<std::string>& c) {
    if (row > 20 && row % 17 == 0) {
      c[2] = fmt_double(std::stod(c[2]) + 4.0);  // range_2_3 + 4 m
      outlier_rows.push_back(row);
    }
    return true;
  });
  const UwbLog log = log_of(text);
  ReplayOptions o = options_from(log);
  o.ekf.range_variance = sc_.params.range_noise.variance();  // a consistent V, so the gate means what it says
  o.gate_sigma = 4.0;
  const ReplayResult r = replay_log(log, sc_.params, o);
  for (int row : outlier_rows) EXPECT_TRUE(r.steps[static_cast<std::size_t>(row)].rejected(1)) << "row " << row;
  const int false_rejections = r.report.rejected - static_cast<int>(outlier_rows.size());
  EXPECT_GE(false_rejections, 0);
  EXPECT_LE(false_rejections, 0.02 * 4 * static_cast<double>(log.rows.size()));
  // Without the gate the outliers pull the estimate away.
  ReplayOptions no_gate = o;
  no_gate.gate_sigma = 0.0;
  EXPECT_GT(replay_log(log, sc_.params, no_gate).report.position_rmse, r.report.position_rmse);
}

TEST_F(ReplayTest, MissingRangesAndIrregularStepsAreHandled) {
  Rng rng(7);
  int blanked = 0;
  const std::string text = edit_rows(sim_log(), [&](int row, std::vector<std::string>& c) {
    if (row > 0 && row % 3 == 0) return false;  // drop a third of the rows: dt of 0.25 s and 0.5 s
    for (int k = 0; k < 4; ++k)
      if (rng.uniform01() < 0.3) {
        c[1 + k] = (k % 2) ? "" : "nan";
        ++blanked;
      }
    return true;
  });
  const UwbLog log = log_of(text);
  const ReplayResult r = replay_log(log, sc_.params, options_from(log));
  int measured = 0;
  for (const auto& p : r.report.pairs) measured += p.measured;
  EXPECT_EQ(measured, 4 * static_cast<int>(log.rows.size()) - blanked);
  for (const auto& s : r.steps) EXPECT_TRUE(s.x_hat.allFinite());
  const ReplayResult full = replay_log(log_of(sim_log()), sc_.params, options_from(log));
  EXPECT_LT(r.report.position_rmse, 3.0 * full.report.position_rmse);
}

TEST_F(ReplayTest, WorldPoseGroundTruthIsTheSameAsRelative) {
  std::string text = "t,range_1_3,range_2_3,range_1_4,range_2_4,v1x,v1y,w1,v2x,v2y,w2,x1,y1,psi1,x2,y2,psi2\n";
  for (int k = 0; k < 5; ++k) {
    const StepRecord& s = run_.steps[static_cast<std::size_t>(k)];
    text += fmt_double(s.t);
    for (int j = 0; j < 4; ++j) text += "," + fmt_double(s.ranges1[static_cast<std::size_t>(j)]);
    for (const auto& u : s.u_meas)
      text += "," + fmt_double(u.v.x()) + "," + fmt_double(u.v.y()) + "," + fmt_double(u.omega);
    for (const auto& p : s.pose)
      text += "," + fmt_double(p.p.x()) + "," + fmt_double(p.p.y()) + "," + fmt_double(p.psi);
    text += "\n";
  }
  const UwbLog log = log_of(text);
  ASSERT_TRUE(log.has_truth);
  for (int k = 0; k < 5; ++k)
    EXPECT_LE(
        (*log.rows[static_cast<std::size_t>(k)].truth - run_.steps[static_cast<std::size_t>(k)].rel_true[0]).norm(),
        1e-12);
}

void expect_log_error(ReplayTest& t, const std::string& text, const std::string& where, const std::string& what) {
  try {
    t.log_of_public(text);
    ADD_FAILURE() << "no error for: " << what;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

const char* kHead = "t,range_1_3,range_2_3,range_1_4,range_2_4,v1x,v1y,w1,v2x,v2y,w2\n";

TEST_F(ReplayTest, BadLogsAreRejectedWithLineAndColumn) {
  const std::string ok = "0,6,6,6,6,0,0,0,0,0,0\n";
  expect_log_error(*this, std::string(kHead) + ok + "0,6,6,6,6,0,0,0,0,0,0\n", "log.csv:3:1", "strictly increasing");
  expect_log_error(*this, std::string(kHead) + "1,6,6,6,6,0,0,0,0,0,0\n" + ok, "log.csv:3:1", "strictly increasing");
  expect_log_error(*this, std::string(kHead) + "0,6,6,6,6,0,0,0,0,0\n", "log.csv:2", "expected 11 cells");
  expect_log_error(*this, std::string(kHead) + "0,6,six,6,6,0,0,0,0,0,0\n", "log.csv:2:3", "expected a number");
  expect_log_error(*this, std::string(kHead) + "0,6,6,6,6,,0,0,0,0,0\n", "log.csv:2:6", "expected a number");
  expect_log_error(*this, "t,range_1_3,range_1_5,v1x,v1y,w1,v2x,v2y,w2\n0,1,1,0,0,0,0,0,0\n", "log.csv:1:3",
                   "range_1_5");
  expect_log_error(*this, "t,range_3_3,v1x,v1y,w1,v2x,v2y,w2\n0,1,0,0,0,0,0,0\n", "log.csv:1:2", "robot 1's tags");
  expect_log_error(*this, "t,range_1_3,v1x,v1y,w1,v2x,v2y,speed\n", "log.csv:1:8", "known column");
  expect_log_error(*this, "t,range_1_3,v1x,v1y,w1,v2x,v2y\n0,1,0,0,0,0,0\n", "log.csv:1", "w2");
  expect_log_error(*this, std::string(kHead), "log.csv", "at least one data row");
}

TEST_F(ReplayTest, HeaderLinesHaveOneFormAndEveryValueIsChecked) {
  const std::string rows = std::string(kHead) + "0,6,6,6,6,0,0,0,0,0,0\n";
  struct Case {
    const char* header;
    const char* where;
    const char* what;
  };
  for (const Case& c :
       {Case{"# ekff: Q=1\n", "log.csv:1:3", "unknown header key"},
        Case{"# ekff: Q=1\n", "log.csv", "params, ekf, init or unicycle"},
        Case{"# a free comment\n", "log.csv:1", "free comments start with '##'"},
        Case{"# ekf: Q=inf\n", "log.csv:1:10", "key 'ekf.Q'"}, Case{"# ekf: Q=1 Q=2\n", "log.csv:1:12", "at most once"},
        Case{"# ekf: V=0\n", "log.csv:1:10", "key 'ekf.V': expected a finite number > 0"},
        Case{"# ekf: P0=-1\n", "log.csv:1:11", "key 'ekf.P0'"},
        Case{"# ekf: beta=nan\n", "log.csv:1:13", "key 'ekf.beta'"},
        Case{"# ekf: Q=1junk\n", "log.csv:1:10", "key 'ekf.Q'"},
        Case{"# init: 1,2,3junk\n", "log.csv:1:9", "three finite numbers"},
        Case{"# params: a.yaml\n# params: b.yaml\n", "log.csv:2:3", "given twice (first on line 1)"},
        Case{"# relsafe-uwb-log 3\n", "log.csv:1", "expected version 1 or 2"}})
    expect_log_error(*this, c.header + rows, c.where, c.what);
  expect_log_error(*this, rows + "# ekf: Q=1\n", "log.csv:3", "header lines go before the column line");
  expect_log_error(*this, std::string(kHead) + "0,6,6,6,6,0,inf,0,0,0,0\n", "log.csv:2:7", "finite");
  // Free comments, blank lines and the version line are fine anywhere they are allowed.
  const UwbLog ok =
      log_of("# relsafe-uwb-log 1\n## recorded in the lab\n\n# ekf: Q=0 V=0.5 P0=0.1 beta=0\n" + rows + "## end\n");
  EXPECT_EQ(ok.rows.size(), 1u);
  EXPECT_EQ(*ok.header.ekf.V, 0.5);
  // A negative range is a measurement (a calibrated radio near 0 m, range noise), read as it is.
  const UwbLog negative = log_of(std::string(kHead) + "0,-0.5,6,6,6,0,0,0,0,0,0\n");
  ASSERT_EQ(negative.rows.size(), 1u);
  EXPECT_EQ(negative.rows[0].ranges(0), -0.5);
}

TEST_F(ReplayTest, EndlessOrHugeInputsEndWithAnError) {
  const std::string path = write("log.csv", std::string(kHead) + "0,6,6,6,6,0,0,0,0,0,0\n1,6,6,6,6,0,0,0,0,0,0\n");
  UwbLogLimits lines;
  lines.max_lines = 2;
  try {
    read_uwb_log(path, sc_.params, lines);
    ADD_FAILURE() << "no error for too many lines";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("log.csv:3: expected at most 2 lines"), std::string::npos) << e.what();
  }
  UwbLogLimits width;
  width.max_line_bytes = 40;
  EXPECT_THROW(read_uwb_log(path, sc_.params, width), InputError);
  width.max_line_bytes = 80;
  EXPECT_EQ(read_uwb_log(path, sc_.params, width).rows.size(), 2u);
  UwbLogLimits bytes;
  bytes.max_bytes = 100;
  EXPECT_THROW(read_uwb_log(path, sc_.params, bytes), InputError);
  // A line without end (as /dev/zero gives) is refused at the line limit, not read to the end.
  const std::string endless = write("endless.csv", std::string(200000, 'x'));
  try {
    uwb_log_params_file(endless);
    ADD_FAILURE() << "no error for an endless line";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("endless.csv:1: expected lines of at most 65536 bytes"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(read_uwb_log(dir_.string(), sc_.params), InputError) << "a directory is not a log";
}

// The streamed replay (UwbLogReader, rows read twice for the calibration) gives the in-memory result.
TEST_F(ReplayTest, StreamedReplayEqualsTheReplayInMemory) {
  const std::string path = write("log.csv", sim_log());
  const UwbLog log = read_uwb_log(path, sc_.params);
  ReplayOptions o = options_from(log);
  o.calibrate_bias = BiasCalibration::constant;
  o.gate_sigma = 3.0;
  const ReplayResult mem = replay_log(log, sc_.params, o);
  struct Sink final : ReplayStepSink {
    int begun = 0;
    std::vector<ReplayStep> steps;
    void begin(const ReplayReport& r) override { begun += r.pairs.size() == 4 ? 1 : 100; }
    void step(const ReplayStep& s) override { steps.push_back(s); }
  } sink;
  UwbLogReader reader(path, sc_.params);
  const ReplayReport streamed = replay_log(reader, sc_.params, o, &sink);
  EXPECT_EQ(sink.begun, 1);
  ASSERT_EQ(sink.steps.size(), mem.steps.size());
  // The kept steps (flat per-pair and per-family storage) hold what the sink received.
  int rejected = 0;
  for (std::size_t k = 0; k < mem.steps.size(); ++k) {
    const ReplayStep& a = sink.steps[k];
    const ReplayStep b = mem.steps[k];
    EXPECT_EQ(a.x_hat, b.x_hat) << k;
    EXPECT_EQ(a.P, b.P) << k;
    EXPECT_EQ(a.t, b.t) << k;
    ASSERT_EQ(b.innovation.size(), 4) << k;
    for (int j = 0; j < 4; ++j)
      EXPECT_TRUE(a.innovation(j) == b.innovation(j) || (std::isnan(a.innovation(j)) && std::isnan(b.innovation(j))))
          << k;
    EXPECT_EQ(a.rejected, b.rejected) << k;
    rejected += static_cast<int>(b.rejected.count());
    ASSERT_EQ(b.family.size(), o.families.size()) << k;
    for (std::size_t f = 0; f < o.families.size(); ++f) {
      EXPECT_EQ(a.family[f].v, b.family[f].v) << k;
      EXPECT_EQ(a.family[f].constraint_value, b.family[f].constraint_value) << k;
      EXPECT_EQ(a.family[f].active, b.family[f].active) << k;
    }
  }
  EXPECT_EQ(rejected, mem.report.rejected);
  EXPECT_EQ(streamed.rows, mem.report.rows);
  EXPECT_EQ(streamed.position_rmse, mem.report.position_rmse);
  EXPECT_EQ(streamed.error_p95, mem.report.error_p95);
  EXPECT_EQ(streamed.pairs[2].bias, mem.report.pairs[2].bias);
  EXPECT_EQ(streamed.pairs[1].truth_residual_std, mem.report.pairs[1].truth_residual_std);
  EXPECT_TRUE(streamed.error_quantiles_exact);
  // The statistics by their definitions (statistics.hpp).
  std::vector<double> errors;
  for (const auto& s : mem.steps) errors.push_back(s.pos_error);
  EXPECT_EQ(mem.report.error_p95, quantile(errors, 0.95));
  ASSERT_EQ(mem.report.truth_rows, static_cast<int>(errors.size())) << "the final row (no vref) has ground truth";
  const NeesBand band = anees_band(3, static_cast<std::int64_t>(errors.size()));
  EXPECT_EQ(mem.report.nees_band_lo, band.lo);
  EXPECT_EQ(mem.report.nees_band_hi, band.hi);
}

TEST_F(ReplayTest, UnicyclesAreAnalysedAtTheirOffsetPointsAsTheSimulatorFiltersThem) {
  // Both robots unicycles with l = 0.1 m, no velocity noise (a unicycle's logged lateral velocity is 0).
  const double l = 0.1;
  const Scenario sc =
      load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"),
                    {{"model={kind: unicycle, offset: 0.1}", "noise.velocity={kind: none}"}, "prop2", ""})
          .front();
  const RunResult run = simulate_run(sc, 4242, true);
  const UwbLog log = log_of(uwb_log_of_run(sc, run, ""));
  ReplayOptions o = options_from(log);
  o.unicycle_offset = l;
  const ReplayResult r = replay_log(log, sc.params, o);
  ASSERT_EQ(r.steps.size(), run.steps.size());
  ASSERT_EQ(r.report.families[2].family, Family::prop2);
  // The simulator's own filter at the offset points, and its (v, ω), reproduced open loop from vref1.
  int active = 0;
  for (std::size_t k = 0; k + 1 < r.steps.size(); ++k) {
    const ReplayStep step = r.steps[k];
    const ReplayFamilyStep& f = step.family[2];
    EXPECT_LE((f.v - run.steps[k].v[0]).norm(), 1e-12) << "step " << k;
    EXPECT_NEAR(f.unicycle.v, run.steps[k].v[0].x(), 1e-12) << "step " << k;
    EXPECT_NEAR(f.unicycle.omega, run.steps[k].omega[0], 1e-12) << "step " << k;
    EXPECT_EQ(f.active, run.steps[k].active[0]) << "step " << k;
    active += f.active;
  }
  EXPECT_GT(active, 0);
  // Every family's (v, ω) is within the unicycle's limits (the filter's box), and (4.5) is checked at
  // the offset points: the counts are bounded by the active rows.
  const double w_max = unicycle_turn_rate_limit(sc.params.limits);
  EXPECT_EQ(r.report.turn_rate_limit, w_max);
  for (const auto& fr : r.report.families) {
    EXPECT_LE(fr.max_abs_omega, w_max + 1e-12) << family_name(fr.family);
    EXPECT_LE(fr.max_abs_forward, unicycle_speed_limit(sc.params.limits) + 1e-12) << family_name(fr.family);
    EXPECT_LE(fr.turn_limited_steps, fr.active_steps);
  }
  // The lateral-velocity check: 0 for unicycles; the holonomic run's log drives sideways.
  EXPECT_EQ(r.report.lateral_speed_rms, 0.0);
  EXPECT_GT(r.report.forward_speed_rms, 0.0);
  EXPECT_FALSE(r.report.lateral_velocity_suspect);
  const ReplayResult holonomic = replay_log(log_of(sim_log()), sc_.params, o);
  EXPECT_GT(holonomic.report.lateral_speed_rms, ReplayReport::kMaxLateralShare * holonomic.report.forward_speed_rms);
  EXPECT_TRUE(holonomic.report.lateral_velocity_suspect);
  // Without the option nothing is mapped.
  o.unicycle_offset = 0.0;
  const ReplayResult plain = replay_log(log, sc.params, o);
  EXPECT_EQ(plain.report.unicycle_offset, 0.0);
  EXPECT_EQ(plain.steps[1].family[2].unicycle.omega, 0.0);
  // A bad l is refused with the option's name: ≤ 0 is holonomic (0) or negative, l ≥ R is too far.
  for (double bad : {-0.1, sc.params.R, 2.0, double(NAN)}) {
    o.unicycle_offset = bad;
    try {
      replay_log(log, sc.params, o);
      ADD_FAILURE() << "l = " << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--unicycle"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("0 < l < R"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace relsafe

namespace relsafe {
namespace {

TEST(ReplaySettings, EachEstimatorSettingFromTheChoiceElseTheHeaderElseTheDefault) {
  UwbLogHeader h;
  h.has_ekf = true;  // a log filtered with the thesis's form, Q and V given
  h.ekf.Q = Eigen::Matrix<double, 6, 1>::Constant(0.004);
  h.ekf.V = 0.05;
  ReplayOptions ro;
  const std::string source =
      set_replay_estimator(ro, h, 4, ReplayEstimatorChoice{std::nullopt, 0.2, std::nullopt, 0.5, ""});
  EXPECT_EQ(ro.ekf.process_noise, ProcessNoise::per_step);
  EXPECT_EQ(ro.ekf.Q, 0.004 * Mat6::Identity());  // the header's
  EXPECT_EQ(ro.ekf.range_variance, 0.2);          // the choice beats the header
  EXPECT_EQ(ro.P0, 0.1 * Mat3::Identity());       // neither: the default
  EXPECT_EQ(ro.ekf.beta, 0.5);
  EXPECT_NE(source.find("'# ekf:' line"), std::string::npos) << source;
  const nlohmann::json j = replay_estimator_json(ro);
  EXPECT_EQ(j["Q"], 0.004);
  EXPECT_EQ(j["V"], 0.2);
  EXPECT_EQ(j["bias"], "none");
  // A log without an `# ekf:` line: the recommended continuous-time estimator, the choice on top.
  ReplayOptions fresh;
  set_replay_estimator(fresh, UwbLogHeader{}, 4,
                       ReplayEstimatorChoice{std::nullopt, 0.2, std::nullopt, std::nullopt, ""});
  EXPECT_EQ(fresh.ekf.process_noise, recommended_log_estimator().process_noise);
  EXPECT_EQ(fresh.ekf.range_variance, 0.2);
  // A per-step Q does not fit a continuous-time estimator: refused, naming the option.
  EXPECT_THROW(set_replay_estimator(fresh, UwbLogHeader{}, 4,
                                    ReplayEstimatorChoice{0.01, std::nullopt, std::nullopt, std::nullopt, ""}),
               InputError);
}

TEST(ReplaySettings, TheParameterFileComesFromTheOptionElseTheLogsParamsLine) {
  const auto dir = std::filesystem::temp_directory_path() / "relsafe_replay_params_test";
  std::filesystem::create_directories(dir / "logs");
  const std::string log = (dir / "logs" / "run.uwb.csv").string();
  std::ofstream(log) << "# params: ../p.yaml\nt,range_1_3\n0,1\n";
  EXPECT_EQ(replay_parameter_file(log, "given.yaml", "--params"), "given.yaml");
  EXPECT_EQ(replay_parameter_file(log, "", "--params"), (dir / "p.yaml").lexically_normal().string());
  std::ofstream(log) << "t,range_1_3\n0,1\n";
  try {
    replay_parameter_file(log, "", "--params");
    ADD_FAILURE() << "no # params: line accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "params");
    EXPECT_NE(std::string(e.what()).find("expected --params PARAMS.yaml"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST(SummaryJson, TheDocumentHasTheHeaderAndOneEntryPerVariant) {
  std::vector<Scenario> scs =
      load_scenario(testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"), {{"simulation.duration=5"}, "", ""});
  ASSERT_EQ(scs.size(), 2u);
  nlohmann::json j = simulation_summary_json("s.yaml", {"simulation.duration=5"}, scs.front());
  EXPECT_EQ(j["command"], "simulate");
  EXPECT_EQ(j["seed"], scs.front().seed);
  EXPECT_EQ(j["collision_distance"], 2.0 * scs.front().params.R);
  EXPECT_TRUE(j["variants"].is_array() && j["variants"].empty());
  CampaignOptions co;
  co.runs = 2;
  co.seed = 3;
  std::vector<nlohmann::json> runs;
  co.on_run = [&](int k, const RunResult& r) { runs.push_back(run_summary_json(r.summary, k)); };
  const CampaignResult res = run_campaign(scs[1], co);
  const nlohmann::json v = variant_summary_json(variant_name(scs[1]), scs[1], res.totals, 2, runs);
  EXPECT_EQ(v["name"], "prop2");
  EXPECT_EQ(v["filter"], "prop2");
  EXPECT_EQ(v["totals"]["runs"], 2);
  EXPECT_EQ(v["totals"]["min_distance"], res.totals.min_distance);
  ASSERT_EQ(v["runs"].size(), 2u);
  EXPECT_EQ(v["runs"][1]["run"], 1);
  EXPECT_EQ(v["runs"][1]["seed"], run_seed(3, 1));
}

}  // namespace
}  // namespace relsafe
