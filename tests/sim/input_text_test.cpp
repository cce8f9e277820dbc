// input_text.hpp and the strictness of every YAML reader: regular files of bounded size, UTF-8, one document,
// keys used once; scenarios blame their own `set:` and variants; overrides that would do nothing are refused.
#include "relsafe/sim/input_text.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/params.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/testing/bundled.hpp"

namespace {
using namespace relsafe;
namespace fs = std::filesystem;

const std::string kParams = relsafe::testing::read_file(relsafe::testing::example_path("params/thesis-4.4.yaml"));

/// `text` (the bundled set's by default) with its first `from` replaced by `to`.
std::string text_with(const std::string& from, const std::string& to, std::string text = kParams) {
  return relsafe::testing::replace_first(std::move(text), from, to);
}

/// The InputError `f` throws (a failure if it throws nothing or something else).
template <class F>
InputError input_error_of(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return InputError("", "", "");
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", "", "");
}

InputError params_error(const std::string& text) {
  return input_error_of([&] { parse_parameter_set(text, "p.yaml"); });
}

class ScratchDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("relsafe_input_text_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path dir_;
};

TEST(StrictYaml, DuplicateKeysAreRefusedAtEveryLevel) {
  // the first would win silently: R = 0.5 loaded, R = -1 ignored
  InputError e = params_error(text_with("  R: 0.5\n", "  R: 0.5\n  R: -1\n"));
  EXPECT_EQ(e.key(), "safety.R");
  EXPECT_NE(std::string(e.what()).find("again at line"), std::string::npos) << e.what();
  EXPECT_EQ(params_error(kParams + "name: again\n").key(), "name");
  EXPECT_EQ(params_error(text_with("{M: 0.1, Mdot: 0.0}", "{M: 0.1, M: 0.2}")).key(), "safety.iss.M");
  EXPECT_EQ(params_error(kParams + "safety: {R: 1}\n").key(), "safety");
  // inside a list
  EXPECT_NO_THROW(require_strict_yaml("a: [{x: 1}, {x: 2}]\n", "t"));
  EXPECT_EQ(input_error_of([] { require_strict_yaml("a: [{x: 1}, {y: 1, y: 2}]\n", "t"); }).key(), "a[1].y");
}

TEST(StrictYaml, OneDocumentOnly) {
  const InputError e = params_error(kParams + "---\nsafety: {R: -1}\n");
  EXPECT_NE(std::string(e.what()).find("one YAML document"), std::string::npos) << e.what();
  EXPECT_NO_THROW(parse_parameter_set("---\n" + kParams, "p.yaml"));  // an explicit start of the one document is fine
}

TEST(StrictYaml, KeysAreScalars) {
  const InputError e = input_error_of([] { require_strict_yaml("? [a, b]\n: 1\n", "t"); });
  EXPECT_NE(std::string(e.what()).find("plain scalar keys"), std::string::npos) << e.what();
}

TEST(StrictYaml, AliasesAreNotExpandedByTheCheck) {
  // a "billion laughs" document: the check walks events, so it is instant; loading refuses the set quickly
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'j'; ++c)
    bomb += fmt::format("{0}: &{0} [*{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}]\n", c,
                        static_cast<char>(c - 1));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NO_THROW(require_strict_yaml(bomb, "bomb.yaml"));
  EXPECT_THROW(parse_parameter_set(bomb, "bomb.yaml"), InputError);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

TEST(Utf8, InvalidBytesAreRefusedWithTheirPlace) {
  const InputError e = params_error(text_with("name: thesis-4.4", "name: th\xE9sis"));
  EXPECT_EQ(e.source(), "p.yaml");
  const std::string what = e.what();
  EXPECT_NE(what.find("UTF-8"), std::string::npos) << what;
  EXPECT_NE(what.find("0xE9"), std::string::npos) << what;
  const auto name_line =
      1 + std::count(kParams.begin(), kParams.begin() + static_cast<long>(kParams.find("name:")), '\n');
  EXPECT_NE(what.find(fmt::format("line {}, column 9", name_line)), std::string::npos) << what;
  for (const char* bad : {"\xC0\xAF", "\xED\xA0\x80", "\xF4\x90\x80\x80", "\x80", "\xE2\x82", "\xFF"})
    EXPECT_THROW(require_utf8(std::string("ok ") + bad + " ok", "t"), InputError) << "accepted " << bad;
  EXPECT_NO_THROW(require_utf8("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80 \xEF\xBB\xBF", "t"));  // é € 😀 BOM
}

TEST_F(ScratchDir, DirectoriesDevicesAndLargeFilesAreRefused) {
  const std::string dir = dir_.string();
  EXPECT_NE(std::string(input_error_of([&] { load_parameter_set(dir); }).what()).find("got a directory"),
            std::string::npos);
  EXPECT_NE(std::string(input_error_of([] { load_parameter_set("/dev/zero"); }).what()).find("device"),
            std::string::npos);
  EXPECT_NE(std::string(input_error_of([&] { load_scenario(dir); }).what()).find(dir), std::string::npos);
  const std::string p = write("p.yaml", kParams);
  EXPECT_EQ(read_input_file(p, "parameter set", kParams.size()), kParams);  // exactly at the cap: read
  const InputError big = input_error_of([&] { read_input_file(p, "parameter set", kParams.size() - 1); });
  EXPECT_EQ(big.source(), p);
  EXPECT_NE(std::string(big.what()).find("at most"), std::string::npos) << big.what();
  EXPECT_NE(std::string(input_error_of([&] { load_parameter_set(p + ".missing"); }).what()).find("cannot open"),
            std::string::npos);
}

// ------------------------------------------------------------------ scenarios -----------------------------------

const std::string kScenario =
    relsafe::testing::read_file(relsafe::testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"));

TEST_F(ScratchDir, ScenarioOwnSetIsBlamedOnTheScenario) {
  write("params.yaml", kParams);
  const std::string s = write("s.yaml", text_with("params: ../params/thesis-4.4.yaml",
                                                  "params: params.yaml\nset:\n  params.safety.R: -1", kScenario));
  const InputError e = input_error_of([&] { load_scenario(s); });
  EXPECT_EQ(e.source(), s);
  EXPECT_EQ(e.key(), "set.params.safety.R");
  EXPECT_NE(std::string(e.what()).find("expected a number > 0"), std::string::npos) << e.what();
  // a whole mapping set at once: the error names the key below it
  const std::string m = write(
      "m.yaml",
      text_with("params: ../params/thesis-4.4.yaml",
                "params: params.yaml\nset:\n  params.sensors.range_noise: {kind: uniform, half_width: -1}", kScenario));
  EXPECT_EQ(input_error_of([&] { load_scenario(m); }).key(), "set.params.sensors.range_noise.half_width");
  // a variant's set
  const std::string v = write(
      "v.yaml", text_with("{name: prop2, set: {filter.family: prop2}}", "{name: prop2, set: {filter.family: prop3}}",
                          text_with("params: ../params/thesis-4.4.yaml", "params: params.yaml", kScenario)));
  const InputError ve = input_error_of([&] { load_scenario(v); });
  EXPECT_EQ(ve.key(), "variants[1].set.filter.family");
  // an error in the referenced file itself stays the file's
  const std::string bad_params = write("bad.yaml", text_with("R: 0.5", "R: -2"));
  const std::string b = write("b.yaml", text_with("params: ../params/thesis-4.4.yaml", "params: bad.yaml", kScenario));
  const InputError be = input_error_of([&] { load_scenario(b); });
  EXPECT_EQ(be.source(), bad_params);
  EXPECT_EQ(be.key(), "safety.R");
}

TEST_F(ScratchDir, ScenarioTextEntryPointAndDescriptions) {
  write("params.yaml", kParams);
  const std::string text = text_with("params: ../params/thesis-4.4.yaml", "params: params.yaml", kScenario);
  const std::string source = (dir_ / "inline.yaml").string();
  EXPECT_EQ(parse_scenario(text, source).size(), 2u);
  EXPECT_EQ(input_error_of([&] {
              parse_scenario(text_with("{name: cor1, set:", "{name: cor1, description: [a, b], set:", text), source);
            }).key(),
            "variants[0].description");
  const std::string line =
      text.substr(text.find("\ndescription:") + 1,
                  text.find('\n', text.find("\ndescription:") + 1) - text.find("\ndescription:") - 1);
  const InputError d = input_error_of([&] { parse_scenario(text_with(line, "description: {a: 1}", text), source); });
  EXPECT_EQ(d.source(), source);
  EXPECT_EQ(d.key(), "description");
}

TEST_F(ScratchDir, AMissingParameterSetNamesTheScenarioAndItsKey) {
  const std::string source = (dir_ / "alone.yaml").string();  // ../params/ does not exist next to it
  const InputError e = input_error_of([&] { parse_scenario(kScenario, source); });
  EXPECT_EQ(e.source(), source);
  EXPECT_EQ(e.key(), "params");
  EXPECT_NE(e.expected().find("'../params/thesis-4.4.yaml'"), std::string::npos) << e.what();
  std::filesystem::create_directories(dir_ / "dir" / "params.yaml");
  EXPECT_EQ(input_error_of([&] {
              parse_scenario(text_with("params: ../params/thesis-4.4.yaml", "params: dir/params.yaml", kScenario),
                             source);
            }).key(),
            "params");
}

TEST_F(ScratchDir, OverridesThatWouldDoNothingAreRefused) {
  const std::string s = relsafe::testing::example_path("scenarios/s442_cor1_vs_prop2.yaml");
  ScenarioLoadOptions o;
  o.overrides = {"simulation.duration="};
  EXPECT_EQ(input_error_of([&] { load_scenario(s, o); }).key(), "simulation.duration");
  o.overrides = {"variants=[]"};
  EXPECT_EQ(input_error_of([&] { load_scenario(s, o); }).key(), "variants");
  o.overrides = {"set.filter.family=prop2"};
  EXPECT_EQ(input_error_of([&] { load_scenario(s, o); }).key(), "set.filter.family");
  o.overrides = {"noise.velocity={kind: none, kind: uniform}"};  // duplicate key inside a value
  EXPECT_THROW(load_scenario(s, o), InputError);
  o.overrides = {"params.name=caf\xE9"};
  EXPECT_THROW(load_scenario(s, o), InputError);
  o.overrides = {"filter.activation_range=3"};  // an ordinary override still works
  EXPECT_EQ(load_scenario(s, o).front().filter.activation_range, 3.0);
}

TEST(ScenarioSteps, DurationOverTsGivesOneToTheCapSteps) {
  const std::string s = relsafe::testing::example_path("scenarios/s442_cor1_vs_prop2.yaml");
  for (const char* ts : {"estimator.Ts=1e308", "estimator.Ts=1e-300", "estimator.Ts=1e-5"}) {
    ScenarioLoadOptions o;
    o.overrides = {ts};
    EXPECT_EQ(input_error_of([&] { load_scenario(s, o); }).key(), "simulation.duration") << ts;
  }
  ScenarioLoadOptions o;
  o.overrides = {"estimator.Ts=150"};  // one step
  EXPECT_NO_THROW(load_scenario(s, o));
}

}  // namespace
