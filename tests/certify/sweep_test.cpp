// Design-space sweeps (certify/sweep.hpp): the spec's refusals (each names the spec file and the key),
// the cell enumeration (grid and Halton sample), a cell's record as a function of the spec and its
// index alone, and the cell files of the resume store (a damaged file is never taken for a result).
#include "relsafe/certify/sweep.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <set>

#include "relsafe/core/random.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/testing/bundled.hpp"

namespace fs = std::filesystem;

namespace relsafe::certify {
namespace {

class SweepSpecTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("relsafe_sweep_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Writes a spec whose base is the bundled thesis-4.4 set (or `base`) and returns its path.
  std::string spec(const std::string& body, const std::string& base = testing::example_path("params/thesis-4.4.yaml")) {
    const fs::path p = dir_ / "spec.yaml";
    std::ofstream(p) << "base: " << base << "\n" << body;
    return p.string();
  }

  /// The InputError of loading `body`, which must name the spec file and contain `key`.
  void expect_refused(const std::string& body, const std::string& key, bool force = false) {
    const std::string path = spec(body);
    try {
      load_sweep_spec(path, force);
      ADD_FAILURE() << "accepted:\n" << body;
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), path) << e.what();
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }

  fs::path dir_;
};

constexpr const char* kQuick = "compute: {claims: [cor1.boundary], max_boxes: 1000, search_budget: 100}\n";

TEST_F(SweepSpecTest, RefusesUnknownKeysAtEveryLevel) {
  expect_refused(std::string("axes: [{key: safety.R, values: [0.5]}]\n") + kQuick + "colour: red\n", "colour");
  expect_refused(std::string("axes: [{key: safety.R, values: [0.5], step: 1}]\n") + kQuick, "step");
  expect_refused("axes: [{key: safety.R, values: [0.5]}]\ncompute: {claims: [cor1.boundary], boxes: 5}\n",
                 "compute.boxes");
  expect_refused("axes: [{key: safety.R, values: [0.5]}]\ncompute: {claims: [no.such.claim]}\n", "no.such.claim");
}

TEST_F(SweepSpecTest, RefusesEmptyAndNonNumericAxes) {
  expect_refused(std::string("axes: []\n") + kQuick, "axes");
  expect_refused(std::string("axes: [{key: safety.R, values: []}]\n") + kQuick, "safety.R");
  expect_refused(std::string("axes: [{key: safety.R, values: [0.5, abc]}]\n") + kQuick, "abc");
  expect_refused(std::string("axes: [{key: safety.R, linspace: [0.4, 0.6, 0]}]\n") + kQuick, "safety.R (linspace)");
  expect_refused(std::string("axes: [{key: safety.R, linspace: [0.4, 0.6, 2.5]}]\n") + kQuick, "safety.R (linspace)");
  expect_refused(std::string("axes: [{key: safety.alpha, logspace: [0, 1, 3]}]\n") + kQuick, "bounds > 0");
  expect_refused(std::string("axes: [{key: safety.alpha, logspace: [0.1, -1, 3]}]\n") + kQuick, "bounds > 0");
}

TEST_F(SweepSpecTest, RefusesKeysAndValuesTheBaseRefuses) {
  expect_refused(std::string("axes: [{key: safety.nonsense, values: [1]}]\n") + kQuick, "safety.nonsense");
  // gamma must be >= 0: the parameter-set loader's own refusal, as the spec's error with the axis key
  expect_refused(std::string("axes: [{key: safety.gamma, values: [0.1, -0.2]}]\n") + kQuick, "safety.gamma");
  expect_refused(std::string("axes: [{key: inputs.v_box, values: [1]}]\n") + kQuick, "inputs.v_box");
}

TEST_F(SweepSpecTest, RefusesWhatContradictsAParameterSetBase) {
  expect_refused(std::string("axes: [{key: estimator.Ts, values: [0.1]}]\n") + kQuick,
                 "scenario key needs a scenario base");
  expect_refused("axes: [{key: safety.R, values: [0.5]}]\ncompute: {monte_carlo: {runs: 4}}\n", "compute.monte_carlo");
  expect_refused(std::string("variant: a\naxes: [{key: safety.R, values: [0.5]}]\n") + kQuick, "variant");
}

TEST_F(SweepSpecTest, RefusesMoreCellsThanTheLimitUnlessForced) {
  const std::string big =
      std::string(
          "axes: [{key: safety.alpha, linspace: [0.1, 1, 400]}, {key: safety.R, linspace: [0.4, 0.6, 400]}]\n") +
      kQuick;
  expect_refused(big, "--force");
  EXPECT_EQ(sweep_cell_count(load_sweep_spec(spec(big), true)), 160000);
}

TEST_F(SweepSpecTest, RefusesABadShard) {
  for (const char* bad : {"2/2", "1", "a/2", "-1/2", "0/0", "1/2/3", ""})
    EXPECT_THROW(parse_sweep_shard(bad, "--shard"), InputError) << bad;
  EXPECT_EQ(parse_sweep_shard("1/3", "--shard").index, 1);
  EXPECT_EQ(parse_sweep_shard("1/3", "--shard").count, 3);
}

TEST_F(SweepSpecTest, GridCellsAreTheMixedRadixOfTheIndexLastAxisFastest) {
  const SweepSpec s = load_sweep_spec(
      spec(std::string("axes: [{key: safety.alpha, values: [0.25, 0.5]}, {key: safety.R, linspace: [0.4, 0.6, 3]}]\n") +
           kQuick));
  ASSERT_EQ(sweep_cell_count(s), 6);
  EXPECT_EQ(sweep_keys(s), (std::vector<std::string>{"safety.alpha", "safety.R"}));
  std::set<std::vector<double>> seen;
  for (long long i = 0; i < 6; ++i) {
    const auto v = sweep_cell_values(s, i);
    EXPECT_EQ(v[0], i < 3 ? 0.25 : 0.5);
    EXPECT_EQ(v[1], s.axes[1].values[static_cast<std::size_t>(i % 3)]);
    seen.insert(v);
  }
  EXPECT_EQ(seen.size(), 6u);
  EXPECT_EQ(s.axes[1].values.front(), 0.4);  // ends exactly as written
  EXPECT_EQ(s.axes[1].values.back(), 0.6);
  // a pair key takes the value for both robots
  const SweepSpec g =
      load_sweep_spec(spec(std::string("axes: [{key: safety.gamma, logspace: [0.1, 0.4, 3]}]\n") + kQuick));
  EXPECT_NEAR(g.axes[0].values[1], 0.2, 1e-15);
  EXPECT_EQ(sweep_cell_overrides(g, 2), (std::vector<std::string>{"safety.gamma=[0.4, 0.4]"}));
}

TEST_F(SweepSpecTest, HaltonPointsAreRadicalInversesWithTheSeedsRotation) {
  const SweepSpec s = load_sweep_spec(spec(
      std::string("sample: {method: halton, count: 8, seed: 0, box: {safety.alpha: [1, 2], safety.R: [0.4, 0.7]}}\n") +
      kQuick));
  ASSERT_EQ(sweep_cell_count(s), 8);
  // index 0 is point 1: 1/2 in base 2, 1/3 in base 3; index 2 is point 3: 3/4, 1/9
  EXPECT_EQ(sweep_cell_values(s, 0)[0], 1.5);
  EXPECT_NEAR(sweep_cell_values(s, 0)[1], 0.4 + 0.3 / 3.0, 1e-15);
  EXPECT_EQ(sweep_cell_values(s, 2)[0], 1.75);
  EXPECT_NEAR(sweep_cell_values(s, 2)[1], 0.4 + 0.3 / 9.0, 1e-15);
  const SweepSpec r = load_sweep_spec(
      spec(std::string("sample: {count: 8, seed: 7, box: {safety.alpha: [1, 2], safety.R: [0.4, 0.7]}}\n") + kQuick));
  const double shift = r.sample->shift[0];
  EXPECT_GT(shift, 0.0);
  for (long long i = 0; i < 8; ++i) {
    const double u = sweep_cell_values(r, i)[0] - 1.0, plain = sweep_cell_values(s, i)[0] - 1.0;
    EXPECT_NEAR(u, plain + shift - (plain + shift >= 1.0 ? 1.0 : 0.0), 1e-15);
  }
  expect_refused(std::string("sample: {method: sobol, count: 8, box: {safety.R: [0.4, 0.7]}}\n") + kQuick, "halton");
  expect_refused(std::string("sample: {count: 8, box: {safety.R: [0.7, 0.4]}}\n") + kQuick, "lo < hi");
}

TEST_F(SweepSpecTest, ACellsRecordDependsOnlyOnTheSpecAndItsIndex) {
  const SweepSpec s = load_sweep_spec(spec(
      "axes: [{key: safety.gamma, values: [0.1, 0.5]}]\n"
      "compute: {claims: [cor1.boundary, prop2.boundary], feasibility: true, max_boxes: 1000, search_budget: 200, seed: 3}\n"));
  const std::string a1 = evaluate_sweep_cell(s, 1), a0 = evaluate_sweep_cell(s, 0);
  EXPECT_EQ(evaluate_sweep_cell(s, 0), a0);  // order and repetition do not matter
  EXPECT_EQ(evaluate_sweep_cell(s, 1), a1);
  EXPECT_NE(a0, a1);
  const auto rec = nlohmann::json::parse(a1);
  EXPECT_EQ(rec["seeds"]["certificate"].get<std::uint64_t>(), run_seed(3, 1));
  EXPECT_EQ(rec["claims"]["cor1.boundary"]["verdict"], "falsified");  // Cor. 1 ignores the error (thesis §4.2)
  EXPECT_LT(rec["claims"]["cor1.boundary"]["margin"].get<double>(), 0.0);
  // a larger error bound cannot shrink the infeasible region of Prop. 2
  const auto rec0 = nlohmann::json::parse(a0);
  EXPECT_GE(rec["feasibility"]["prop2"]["infeasible_radius_worst"].get<double>(),
            rec0["feasibility"]["prop2"]["infeasible_radius_worst"].get<double>());
  // the CSV row follows the header's columns
  const std::string header = sweep_csv_header(s), row = sweep_csv_row(s, a1);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(row.begin(), row.end(), ','));
  EXPECT_EQ(row.rfind("1,0.5,", 0), 0u) << row;
  const auto j = sweep_json(s, {a0, a1});
  EXPECT_EQ(j["counts"]["cor1.boundary"]["falsified"].get<int>(), 2);
}

TEST_F(SweepSpecTest, CellFilesDetectDamageAndForeignSpecs) {
  const SweepSpec s = load_sweep_spec(spec(std::string("axes: [{key: safety.R, values: [0.5, 0.6]}]\n") + kQuick));
  const std::string record = R"({"index":1,"values":[0.6]})";
  const std::string text = encode_sweep_cell(s, 1, record);
  EXPECT_EQ(decode_sweep_cell(s, 1, text), record);
  EXPECT_FALSE(decode_sweep_cell(s, 0, text));                             // another cell's file
  EXPECT_FALSE(decode_sweep_cell(s, 1, text.substr(0, text.size() - 3)));  // truncated
  std::string flipped = text;
  flipped[flipped.size() - 4] ^= 1;
  EXPECT_FALSE(decode_sweep_cell(s, 1, flipped));
  SweepSpec other = s;
  other.hash = fnv1a64_hex("another spec");
  EXPECT_FALSE(decode_sweep_cell(other, 1, text));
  // the manifest gives back the spec's formatting and hash (what sweep-merge works from)
  const SweepSpec back = sweep_spec_from_manifest(sweep_manifest_text(s), "m.json");
  EXPECT_EQ(back.hash, s.hash);
  EXPECT_EQ(sweep_csv_header(back), sweep_csv_header(s));
  EXPECT_EQ(sweep_manifest_hash(sweep_manifest_text(s)), s.hash);
  EXPECT_FALSE(sweep_manifest_hash("{}"));
  // a different spec (here another axis value) has another hash
  EXPECT_NE(load_sweep_spec(spec(std::string("axes: [{key: safety.R, values: [0.5, 0.7]}]\n") + kQuick)).hash, s.hash);
}

TEST_F(SweepSpecTest, TheReportStatesTheRegionAsABoxWhenItIsOne) {
  const SweepSpec s = load_sweep_spec(
      spec(std::string("axes: [{key: safety.gamma, values: [0.1, 0.2, 0.3]}, {key: safety.kb, values: [0.8, 0.9]}]\n") +
           kQuick));
  // cor1.boundary proved where gamma <= 0.2 (made-up verdicts: the report's words, not the prover, are tested)
  std::vector<std::string> records;
  for (long long i = 0; i < sweep_cell_count(s); ++i) {
    const auto v = sweep_cell_values(s, i);
    const bool proved = v[0] <= 0.2;
    nlohmann::json rec{{"index", i}, {"values", v}, {"seeds", nlohmann::json::object()}};
    rec["claims"]["cor1.boundary"] = {{"verdict", proved ? "proved" : "falsified"},
                                      {"margin", proved ? 0.01 * static_cast<double>(i + 1) : -0.5}};
    records.push_back(rec.dump());
  }
  const std::string md = sweep_report_markdown(s, records, {{"cor1.boundary", "heatmaps/x.png"}});
  EXPECT_NE(md.find("cor1.boundary is **proved** for every cell with safety.gamma <= 0.2 (4 cells), and no other"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("cor1.boundary is **falsified** for every cell with safety.gamma = 0.3 (2 cells)"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("smallest certified margin is 0.01, at cell 0"), std::string::npos) << md;
  EXPECT_NE(md.find("![cor1.boundary](heatmaps/x.png)"), std::string::npos);
  // one proved cell in the middle of falsified ones is not a box
  nlohmann::json odd = nlohmann::json::parse(records[5]);
  odd["claims"]["cor1.boundary"] = {{"verdict", "proved"}, {"margin", 0.2}};
  records[5] = odd.dump();
  nlohmann::json hole = nlohmann::json::parse(records[1]);
  hole["claims"]["cor1.boundary"] = {{"verdict", "unknown"}, {"margin", nullptr}};
  records[1] = hole.dump();
  EXPECT_NE(sweep_report_markdown(s, records, {}).find("not one box"), std::string::npos);
  // the heat map: one row per (gamma, kb), worst verdict
  const auto maps = sweep_heatmaps(s, records);
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_EQ(maps[0].stem, "cor1.boundary__safety.gamma__safety.kb");
  EXPECT_NE(maps[0].csv.find("0.1,0.9,1,\n"), std::string::npos) << maps[0].csv;
  EXPECT_NE(maps[0].csv.find("0.3,0.8,2,-0.5\n"), std::string::npos) << maps[0].csv;
}

}  // namespace
}  // namespace relsafe::certify
