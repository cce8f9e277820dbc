// sensor_geometry.hpp: layout files, the layout comparison and the seeded adversarial search.
#include "relsafe/verify/sensor_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "relsafe/sim/input_error.hpp"
#include "relsafe/testing/generators.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::verify;
namespace gen = relsafe::testing;
constexpr double kUniformRangeVar = 0.25 / 3.0;  // thesis-4.4: uniform half-width 0.5

const char* kLayouts = R"(
name: test layouts
layouts:
  - name: thesis
    description: tags on the x axes
    tags1: [[0.2, 0.0], [-0.2, 0.0]]
  - name: triangle
    tags1: [[0.2, 0.0], [-0.1, 0.17], [-0.1, -0.17]]
    tags2: [[0.2, 0.0], [-0.2, 0.0]]
)";

TEST(LayoutFile, ParsesNamesTagsAndTheTags2Default) {
  const LayoutSet s = parse_layout_set(kLayouts, "layouts.yaml");
  EXPECT_EQ(s.name, "test layouts");
  ASSERT_EQ(s.layouts.size(), 2u);
  EXPECT_EQ(s.layouts[0].name, "thesis");
  EXPECT_EQ(s.layouts[0].description, "tags on the x axes");
  EXPECT_TRUE(s.layouts[0].layout.other == s.layouts[0].layout.self);  // tags2 defaults to tags1
  EXPECT_EQ(s.layouts[1].layout.self.cols(), 3);
  EXPECT_EQ(s.layouts[1].layout.other.cols(), 2);
}

void expect_layout_error(const std::string& text, const std::string& key, const std::string& what) {
  try {
    parse_layout_set(text, "bad.yaml");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "bad.yaml");
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(LayoutFile, BadFilesNameTheKey) {
  expect_layout_error("name: x\n", "layouts", "a list of 1 to");
  expect_layout_error("layouts: [{name: a}]\n", "layouts[0].tags1", "tag positions");
  expect_layout_error("layouts: [{name: a, tags1: [[0, 0], [0, 0]]}]\n", "layouts[0].tags1[1]", "distinct");
  expect_layout_error("layouts: [{name: a, tags1: [[0, 0], [1, x]]}]\n", "layouts[0].tags1[1][1]", "a number");
  expect_layout_error("layouts: [{name: a, tags1: [[0, 0]], tag2: [[0, 0]]}]\n", "layouts[0].tag2", "unknown key");
  expect_layout_error("layouts: [{name: a, tags1: [[0, 0]]}, {name: a, tags1: [[0, 0]]}]\n", "layouts[1].name",
                      "not used by another");
  expect_layout_error("layouts: [{name: a, tags1: [[0,0],[1,0],[2,0],[3,0],[4,0],[5,0],[6,0],[7,0],[8,0]]}]\n",
                      "layouts[0].tags1", "1 to 8");
  expect_layout_error("layouts: [unclosed\n", "", "not valid YAML");
  // strict YAML and the parameter schema's tag range, as for parameter sets
  expect_layout_error("layouts: [{name: a, tags1: [[0, 0]], tags1: [[1, 0]]}]\n", "layouts[0].tags1", "once");
  expect_layout_error("layouts: [{name: a, tags1: [[0, 0]]}]\n---\nlayouts: []\n", "", "one YAML document");
  expect_layout_error("name: caf\xe9\nlayouts: [{name: a, tags1: [[0, 0]]}]\n", "", "UTF-8");
  expect_layout_error("layouts: [{name: a, tags1: [[1e308, 0]]}]\n", "layouts[0].tags1[0][0]", "<= 100");
  EXPECT_THROW(load_layout_set("/nonexistent/layouts.yaml"), InputError);
}

GeometrySearchOptions pose_search() {
  GeometrySearchOptions o;
  o.r_min = 1.0;
  o.r_max = 8.0;
  o.starts = 16;
  o.evaluations_per_start = 1500;
  o.seed = 7;
  return o;
}

TEST(GeometrySearch, FindsTheCollinearPosesOfTheThesisLayout) {
  // The least informative pose of the thesis layout: all four tags (nearly) on one line.
  const GeometrySearchResult r = search_sensor_geometry(gen::thesis_tag_layout(), kUniformRangeVar, pose_search());
  ASSERT_FALSE(r.best.empty());
  const GeometryWitness& w = r.best.front();
  EXPECT_TRUE(w.feasible);
  EXPECT_LT(w.objective, 1e-6);
  EXPECT_LT(w.collinearity_width, 1e-3);
  EXPECT_GE(w.pose.head<2>().norm(), 1.0 - 1e-12);
  EXPECT_GT(r.evaluations, 0);
}

TEST(GeometrySearch, SameSeedSameResultForAnyThreadCount) {
  GeometrySearchOptions o = pose_search();
  o.search_layout = true;
  o.collinearity_margin = 0.05;
  o.threads = 1;
  const GeometrySearchResult a = search_sensor_geometry(TagLayout{}, kUniformRangeVar, o);
  o.threads = 2;
  const GeometrySearchResult b = search_sensor_geometry(TagLayout{}, kUniformRangeVar, o);
  o.threads = 5;
  const GeometrySearchResult c = search_sensor_geometry(TagLayout{}, kUniformRangeVar, o);
  ASSERT_EQ(a.best.size(), b.best.size());
  ASSERT_EQ(a.best.size(), c.best.size());
  for (std::size_t i = 0; i < a.best.size(); ++i) {
    EXPECT_EQ(a.best[i].objective, b.best[i].objective);
    EXPECT_EQ(a.best[i].objective, c.best[i].objective);
    EXPECT_TRUE(a.best[i].pose == b.best[i].pose);
    EXPECT_TRUE(a.best[i].layout.self == c.best[i].layout.self);
  }
  EXPECT_EQ(a.evaluations, c.evaluations);
  o.seed = 8;
  const GeometrySearchResult d = search_sensor_geometry(TagLayout{}, kUniformRangeVar, o);
  EXPECT_NE(a.best.front().objective, d.best.front().objective);
}

TEST(GeometrySearch, JointSearchRespectsReachSeparationAndMargin) {
  GeometrySearchOptions o = pose_search();
  o.search_layout = true;
  o.reach = 0.25;
  o.min_separation = 0.1;
  o.collinearity_margin = 0.05;
  o.keep = 3;
  const GeometrySearchResult r = search_sensor_geometry(TagLayout{}, kUniformRangeVar, o);
  ASSERT_FALSE(r.best.empty());
  for (const GeometryWitness& w : r.best) {
    if (!w.feasible) continue;
    for (const TagMatrix* T : {&w.layout.self, &w.layout.other}) {
      for (Eigen::Index i = 0; i < T->cols(); ++i) EXPECT_LE(T->col(i).norm(), 0.25 + 1e-12);
      EXPECT_GE((T->col(0) - T->col(1)).norm(), 0.1 - 1e-6);
    }
    EXPECT_GE(w.collinearity_width, 0.05 - 1e-6);
    EXPECT_EQ(w.rank, 3);  // away from collinearity a 2 + 2 layout keeps full rank
    EXPECT_GT(w.objective, 0.0);
  }
  // Without the margin the adversary reaches the collinear degeneracy.
  o.collinearity_margin = 0.0;
  const GeometrySearchResult z = search_sensor_geometry(TagLayout{}, kUniformRangeVar, o);
  EXPECT_LT(z.best.front().objective, r.best.front().objective);
}

TEST(GeometrySearch, RejectsInconsistentOptions) {
  GeometrySearchOptions o = pose_search();
  o.r_min = 5.0;
  o.r_max = 1.0;
  EXPECT_THROW(search_sensor_geometry(gen::thesis_tag_layout(), kUniformRangeVar, o), std::invalid_argument);
  // Beyond about 1e154 COBYLA's internal arithmetic overflows and it loops without calling back.
  o.r_min = 1.0;
  o.r_max = 1e308;
  EXPECT_THROW(search_sensor_geometry(gen::thesis_tag_layout(), kUniformRangeVar, o), InputError);
}

// A generous time budget changes nothing; a passed one starts nothing and says so.
TEST(GeometrySearch, TimeBudgetStopsBetweenStarts) {
  GeometrySearchOptions o = pose_search();
  const GeometrySearchResult a = search_sensor_geometry(gen::thesis_tag_layout(), kUniformRangeVar, o);
  o.deadline = Deadline::after(3600.0);
  const GeometrySearchResult b = search_sensor_geometry(gen::thesis_tag_layout(), kUniformRangeVar, o);
  EXPECT_EQ(a.stopped_by, kStoppedByEvaluations);
  EXPECT_EQ(b.stopped_by, kStoppedByEvaluations);
  EXPECT_EQ(b.starts_run, o.starts);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.best.front().objective, b.best.front().objective);
  o.starts = 100000;
  o.deadline = Deadline::after(1e-9);
  const GeometrySearchResult c = search_sensor_geometry(gen::thesis_tag_layout(), kUniformRangeVar, o);
  EXPECT_EQ(c.stopped_by, kStoppedByTime);
  EXPECT_LT(c.starts_run, 10);
  EXPECT_LE(c.best.size(), static_cast<std::size_t>(c.starts_run));
}

TEST(LayoutComparison, TriangleBeatsTheThesisLayoutInTheWorstCase) {
  // A third, non-collinear tag on robot 1 removes the collinear rank loss of the 2 + 2 layout.
  const LayoutSet s = parse_layout_set(kLayouts, "layouts.yaml");
  LayoutComparisonOptions o;
  o.grid = parse_grid_spec("x=-4:4:41,y=-4:4:41,psi=0:315:8");
  o.r_min = 1.0;
  o.r_max = 4.0;
  o.search = pose_search();
  std::vector<ObservabilityMap> maps;
  const auto scores = compare_layouts(s, kUniformRangeVar, o, &maps);
  ASSERT_EQ(scores.size(), 2u);
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_GT(scores[0].stats.all_collinear, 0u);
  EXPECT_EQ(scores[0].stats.min_lambda1, 0.0);
  EXPECT_EQ(scores[1].stats.all_collinear, 0u);
  EXPECT_EQ(scores[1].stats.rank_deficient, 0u);
  EXPECT_GT(scores[1].stats.min_lambda1, 0.0);
  EXPECT_GT(scores[1].adversarial.objective, 1e3 * scores[0].adversarial.objective);
  EXPECT_LE(scores[1].adversarial.objective, scores[1].stats.min_lambda1 * (1 + 1e-9));  // search refines the grid
}

}  // namespace
