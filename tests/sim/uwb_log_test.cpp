// The UWB log format, version 2: any tag layout of the parameter set, per-row std columns, robot 2's
// nominal velocity, the estimator options in the `# ekf:` line — written and read back, and refused
// with file:line:column when wrong.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "relsafe/core/random.hpp"
#include "relsafe/sim/estimator_options.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/uwb_log.hpp"
#include "relsafe/testing/bundled.hpp"

namespace relsafe {
namespace {

ParameterSet hexagon_set() { return testing::bundled("hexagon-6"); }

class UwbLogV2 : public ::testing::Test {
 protected:
  void SetUp() override {
    ps_ = hexagon_set();
    dir_ = std::filesystem::temp_directory_path() /
           ("relsafe_uwb_log_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& text) {
    auto p = (dir_ / "log.csv").string();
    std::ofstream(p) << text;
    return p;
  }
  void expect_error(const std::string& text, const std::string& where, const std::string& what) {
    try {
      read_uwb_log(write(text), ps_);
      ADD_FAILURE() << "no error for: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
  /// A header and one row of the hexagon layout, with std columns; `edit` changes the cells of the row.
  std::string one_row(const std::function<void(std::vector<std::string>&)>& edit, const std::string& head = "") {
    UwbLogColumns cols;
    cols.range_std = true;
    std::string text = head + uwb_log_header(ps_, UwbLogHeader{}, cols);
    std::vector<std::string> cells(1 + 36 + 6 + 36, "1");
    edit(cells);
    for (std::size_t i = 0; i < cells.size(); ++i) text += (i ? "," : "") + cells[i];
    return text + "\n";
  }

  ParameterSet ps_;
  std::filesystem::path dir_;
};

TEST_F(UwbLogV2, HexagonLayoutWithStdColumnsAndWorldTruthRoundTrips) {
  UwbLogColumns cols{UwbLogColumns::Truth::world, true, true, true};
  UwbLogHeader h;
  h.init = RelState(1.0, 2.0, 0.5);
  std::string text = uwb_log_header(ps_, h, cols);
  Rng rng(5);
  std::vector<UwbLogRow> written;
  for (int k = 0; k < 20; ++k) {
    UwbLogRow r;
    r.t = 0.5 * k;
    const std::array<Pose2, 2> poses{Pose2{Vec2(rng.uniform(-3, 3), rng.uniform(-3, 3)), rng.uniform(-3, 3)},
                                     Pose2{Vec2(rng.uniform(-3, 3), rng.uniform(-3, 3)), rng.uniform(-3, 3)}};
    r.poses = poses;
    r.truth = relative_state(poses[0], poses[1]);
    r.ranges = ranges(*r.truth, ps_.layout_for(0));
    r.range_std = RangeVector::Constant(36, 0.05 + 0.001 * k);
    if (k % 3 == 0) r.ranges(7) = NAN;     // not measured
    if (k % 4 == 0) r.range_std(9) = NAN;  // std not given
    r.u1 = Twist2{Vec2(0.3, 0.0), 1.2};
    r.u2 = Twist2{Vec2(0.2, 0.0), -1.3};
    r.vref1 = Vec2(0.1, 0.2);
    if (k % 2) r.vref2 = Vec2(-0.1, 0.3);
    written.push_back(r);
    text += uwb_log_row(r, cols);
  }
  const UwbLog log = read_uwb_log(write(text), ps_);
  EXPECT_EQ(log.header.version, 2);
  EXPECT_EQ(log.range_columns.size(), 36u);
  EXPECT_TRUE(log.columns.range_std && log.columns.vref1 && log.columns.vref2);
  EXPECT_EQ(log.columns.truth, UwbLogColumns::Truth::world);
  ASSERT_EQ(log.rows.size(), written.size());
  for (std::size_t k = 0; k < written.size(); ++k) {
    const UwbLogRow& a = written[k];
    const UwbLogRow& b = log.rows[k];
    for (int j = 0; j < 36; ++j) {
      EXPECT_TRUE(a.ranges(j) == b.ranges(j) || (std::isnan(a.ranges(j)) && std::isnan(b.ranges(j)))) << k << " " << j;
      EXPECT_TRUE(a.range_std(j) == b.range_std(j) || (std::isnan(a.range_std(j)) && std::isnan(b.range_std(j))));
    }
    ASSERT_TRUE(b.truth && b.poses);
    EXPECT_LE((*a.truth - *b.truth).norm(), 1e-12);
    EXPECT_EQ(a.vref2.has_value(), b.vref2.has_value());
    EXPECT_EQ(b.u2.omega, -1.3);
  }
}

// A log in memory keeps its rows' pairs in one flat array: rows read back as written, a row without std's
// among rows with them reads back as "not given", and a row of another pair count is refused.
TEST(UwbLogRows, RowsReadBackAsWritten) {
  UwbLogRows rows;
  Rng rng(11);
  std::vector<UwbLogRow> written;
  for (int k = 0; k < 7; ++k) {
    UwbLogRow r;
    r.t = 0.1 * k;
    r.ranges = RangeVector(6);
    for (int j = 0; j < 6; ++j) r.ranges(j) = rng.uniform(0.0, 5.0);
    if (k >= 2) r.range_std = RangeVector::Constant(6, 0.01 * k);
    r.u1 = Twist2{Vec2(rng.uniform(-1, 1), 0.0), rng.uniform(-1, 1)};
    if (k % 2) r.truth = RelState(rng.uniform(-3, 3), rng.uniform(-3, 3), 0.5);
    if (k == 3) r.vref2 = Vec2(0.2, -0.1);
    rows.push_back(r);
    written.push_back(r);
  }
  ASSERT_EQ(rows.size(), written.size());
  EXPECT_EQ(rows.num_ranges(), 6);
  UwbLogRow b;
  for (std::size_t k = 0; k < written.size(); ++k) {
    const UwbLogRow& a = written[k];
    rows.get(k, b);
    EXPECT_EQ(b.t, a.t);
    EXPECT_EQ(b.ranges, a.ranges) << k;
    ASSERT_EQ(b.range_std.size(), 6) << k;
    if (k >= 2) {
      EXPECT_EQ(b.range_std, a.range_std) << k;
    } else {
      EXPECT_TRUE(b.range_std.array().isNaN().all()) << k;
    }
    EXPECT_EQ(b.u1.v, a.u1.v);
    EXPECT_EQ(b.truth.has_value(), a.truth.has_value());
    if (a.truth) {
      EXPECT_EQ(*b.truth, *a.truth);
    }
    EXPECT_EQ(b.vref2.has_value(), k == 3);
  }
  EXPECT_EQ(rows.back().ranges, written.back().ranges);
  UwbLogRow other;
  other.ranges = RangeVector::Zero(4);
  EXPECT_THROW(rows.push_back(other), std::invalid_argument);
  other.ranges = RangeVector::Zero(6);
  other.range_std = RangeVector::Zero(5);
  EXPECT_THROW(rows.push_back(other), std::invalid_argument);
  EXPECT_EQ(rows.size(), written.size());
}

TEST_F(UwbLogV2, StdCellsMustBePositiveNumbersOrBlank) {
  // Column 44 is std_1_7 (t, 36 ranges, 6 velocities, then the std columns).
  const UwbLog blank = read_uwb_log(write(one_row([](auto& c) { c[43] = ""; })), ps_);
  EXPECT_TRUE(std::isnan(blank.rows[0].range_std(0)));
  EXPECT_EQ(blank.rows[0].range_std(1), 1.0);
  for (const char* bad : {"-0.1", "nan", "NaN", "0", "inf", "0.1junk"})
    expect_error(one_row([&](auto& c) { c[43] = bad; }), "log.csv:3:44",
                 "key 'std_1_7': expected a standard deviation > 0 m");
}

TEST_F(UwbLogV2, ColumnsThatNeedMoreTagsThanTheParameterSetAreRefused) {
  const std::string tail = ",v1x,v1y,w1,v2x,v2y,w2\n0,1,0,0,0,0,0,0\n";
  expect_error("t,range_7_8" + tail, "log.csv:1:2", "the log has more tags than the parameter set");
  expect_error("t,range_1_13" + tail, "log.csv:1:2", "m in 7..12");
  expect_error("t,range_1_7,std_1_14,v1x,v1y,w1,v2x,v2y,w2\n0,1,1,0,0,0,0,0,0\n", "log.csv:1:3", "key 'std_1_14'");
  expect_error("t,range_1_7,std_1_8,v1x,v1y,w1,v2x,v2y,w2\n0,1,1,0,0,0,0,0,0\n", "log.csv:1:3",
               "expected the range column of this std column");
  expect_error("t,range_1_7,range_1_7" + tail, "log.csv:1:3", "expected each column once");
  // Any subset of the pairs may be logged; the others are missing in every row.
  const UwbLog some =
      read_uwb_log(write("t,range_2_9,std_2_9" + tail.substr(0, tail.find('\n') + 1) + "0,3,0.1,0,0,0,0,0,0\n"), ps_);
  EXPECT_EQ(some.rows[0].ranges.size(), 36);
  EXPECT_EQ(some.rows[0].ranges(ps_.layout_for(0).range_index(1, 2)), 3.0);
  EXPECT_EQ(some.rows[0].range_std(ps_.layout_for(0).range_index(1, 2)), 0.1);
}

TEST_F(UwbLogV2, Version1LogsRefuseVersion2Features) {
  const std::string v1 = "# relsafe-uwb-log 1\n";
  expect_error(v1 + "t,range_1_7,std_1_7,v1x,v1y,w1,v2x,v2y,w2\n0,1,1,0,0,0,0,0,0\n", "log.csv:2:3",
               "a version 2 column");
  expect_error(v1 + "t,range_1_7,v1x,v1y,w1,v2x,v2y,w2,vref2x,vref2y\n0,1,0,0,0,0,0,0,0,0\n", "log.csv:2:9",
               "a version 2 column");
  // The version line may follow the `# ekf:` line; the entries are read by its version.
  expect_error("# ekf: prediction=exact_se2\n" + v1 + "t,range_1_7,v1x,v1y,w1,v2x,v2y,w2\n0,1,0,0,0,0,0,0\n",
               "log.csv:1:8", "key 'ekf.prediction': a version 2 entry");
  expect_error(v1 + "# ekf: Q=0,0,0,0,0,0\nt,range_1_7,v1x,v1y,w1,v2x,v2y,w2\n0,1,0,0,0,0,0,0\n", "log.csv:2:10",
               "expected one number");
}

TEST_F(UwbLogV2, EkfHeaderCarriesEveryEstimatorOption) {
  EkfConfig cfg = EkfConfig::continuous_time({{{1e-3, 2e-3}, {3e-3, 4e-3}}});
  cfg.range_variance = 0.02;
  cfg.common_mode_variance = 0.004;
  RangeVector c(36), s(36);
  for (int k = 0; k < 36; ++k) {
    c(k) = -0.2 + 0.01 * k;
    s(k) = 0.03 - 0.001 * k;
  }
  cfg.bias = RangeBias::affine(c, s);
  cfg.beta = 0.25;
  const Mat3 P0 = Vec3(0.1, 0.2, 0.3).asDiagonal();
  UwbLogHeader h;
  h.has_ekf = true;
  h.ekf = estimator_spec_of(cfg, P0);
  std::string row = "0";
  for (int k = 0; k < 36; ++k) row += ",1";
  const UwbLog log = read_uwb_log(write(uwb_log_header(ps_, h, {}) + row + ",0,0,0,0,0,0\n"), ps_);
  ASSERT_TRUE(log.header.has_ekf);
  EkfConfig back;  // the thesis's defaults, then the header
  Mat3 P0_back = Mat3::Identity();
  apply_estimator_spec(log.header.ekf, 36, back, P0_back);
  EXPECT_EQ(back.prediction, EkfPrediction::exact_se2);
  EXPECT_EQ(back.process_noise, ProcessNoise::continuous);
  EXPECT_EQ(back.update, EkfUpdate::sequential);
  EXPECT_EQ(back.noise_density[1].angular, 4e-3);
  EXPECT_EQ(back.noise_density[0].linear, 1e-3);
  EXPECT_EQ(back.range_variance, 0.02);
  EXPECT_EQ(back.common_mode_variance, 0.004);
  EXPECT_EQ(back.bias.kind, RangeBias::Kind::affine);
  EXPECT_EQ(back.bias.offset, c);
  EXPECT_EQ(back.bias.slope, s);
  EXPECT_EQ(back.beta, 0.25);
  EXPECT_EQ(P0_back, P0);
}

TEST_F(UwbLogV2, EkfHeaderEntriesAreChecked) {
  const std::string rows = "t,range_1_7,v1x,v1y,w1,v2x,v2y,w2\n0,1,0,0,0,0,0,0\n";
  struct Case {
    const char* header;
    const char* where;
    const char* what;
  };
  for (const Case& c :
       {Case{"# ekf: prediction=euler\n", "log.csv:1:19", "key 'ekf.prediction': expected euler_thesis or exact_se2"},
        Case{"# ekf: update=batch\n", "log.csv:1:15", "expected joint or sequential"},
        Case{"# ekf: linear=0.1\n", "log.csv:1:8", "linear and angular only with process_noise continuous"},
        Case{"# ekf: process_noise=continuous Q=1\n", "log.csv:1:8", "Q only with process_noise per_step"},
        Case{"# ekf: bias=constant bias_offset=0.1,0.2\n", "log.csv:1:34", "one number or 36 (one per pair)"},
        Case{"# ekf: bias_offset=0.1\n", "log.csv:1:8", "key 'ekf.bias': expected no bias offsets"},
        Case{"# ekf: bias=affine bias_offset=0.1 bias_slope=-1\n", "log.csv:1:47", "a slope > -1"},
        Case{"# ekf: common_mode=-0.1\n", "log.csv:1:20", "key 'ekf.common_mode': expected a finite number >= 0"},
        Case{"# ekf: V=1e9\n", "log.csv:1:10", "at most 1e6"},
        Case{"# ekf: linear=0.1,0.2,0.3 process_noise=continuous\n", "log.csv:1:15", "one density or two"},
        Case{"# ekf: speed=1\n", "log.csv:1:8", "expected entries key=value with key prediction"}})
    expect_error(c.header + rows, c.where, c.what);
}

TEST_F(UwbLogV2, UnicycleHeaderLineGivesTheOffsetAndIsChecked) {
  const std::string rows = "t,range_1_7,v1x,v1y,w1,v2x,v2y,w2\n0,1,0,0,0,0,0,0\n";
  EXPECT_FALSE(read_uwb_log(write(rows), ps_).header.unicycle_offset.has_value());
  EXPECT_EQ(read_uwb_log(write("# unicycle: 0.125\n" + rows), ps_).header.unicycle_offset, 0.125);
  // Written and read back to the bit.
  UwbLogHeader h;
  h.unicycle_offset = 0.1 / 3.0;
  const std::string written = uwb_log_header(ps_, h, UwbLogColumns{});
  EXPECT_NE(written.find("# unicycle: "), std::string::npos);
  EXPECT_EQ(read_uwb_log(write(written + "0" + std::string(36, ',') + ",0,0,0,0,0,0\n"), ps_).header.unicycle_offset,
            0.1 / 3.0);
  for (const char* bad : {"0", "-0.1", "nan", "inf", "0.1m", "0.1,0.2"})
    expect_error(std::string("# unicycle: ") + bad + "\n" + rows, "log.csv:1:13",
                 "key 'unicycle': expected the unicycles' offset l > 0 (m) of the steered point");
  expect_error("# unicycle:\n" + rows, "log.csv:1:3", "key 'unicycle'");
  expect_error("# unicycle: 0.1\n# unicycle: 0.1\n" + rows, "log.csv:2:3", "given twice");
}

}  // namespace
}  // namespace relsafe
