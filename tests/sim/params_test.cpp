// params.hpp: parameter-set parsing and validation. A valid set (the DESIGN.md example) loads with the right
// values and defaults; each bad input throws relsafe::InputError naming the file, the key path and what was expected.
#include "relsafe/sim/params.hpp"

#include <gtest/gtest.h>

#include <string>

#include "relsafe/sim/input_error.hpp"
#include "relsafe/testing/bundled.hpp"

namespace {
using namespace relsafe;

const std::string kValid = R"(name: thesis-4.4
safety:
  R: 0.5
  alpha: 0.5
  w: [0.5, 0.5]
  gamma: [0.3, 0.3]
  kb: 0.7072
  eta: 0.5
  iss: {M: 0.1, Mdot: 0.0}
  moments: {m1: 0.125, m2: 0.02}
inputs:
  v_box: [[-0.5, 0.5], [-0.5, 0.5]]
  omega: [-0.15, 0.15]
domain:
  rho_max: 8.0
sensors:
  tags1: [[0.2, 0.0], [-0.2, 0.0]]
  tags2: [[0.2, 0.0], [-0.2, 0.0]]
  range_noise: {kind: uniform, half_width: 0.5}
)";

// kValid with the first occurrence of `from` replaced by `to` (the replacement must apply).
std::string with(const std::string& from, const std::string& to, std::string text = kValid) {
  return relsafe::testing::replace_first(std::move(text), from, to);
}

void expect_input_error(const std::string& yaml, const std::string& key, const std::string& what_also = "") {
  try {
    parse_parameter_set(yaml, "test.yaml");
    ADD_FAILURE() << "no InputError for key " << key << " in\n" << yaml;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("test.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find(key), std::string::npos) << what;
    EXPECT_NE(what.find("expected"), std::string::npos) << what;
    if (!what_also.empty()) {
      EXPECT_NE(what.find(what_also), std::string::npos) << what;
    }
    EXPECT_EQ(e.key(), key) << what;
    EXPECT_EQ(e.source(), "test.yaml") << what;
    EXPECT_FALSE(e.expected().empty());
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type for key " << key << ": " << e.what();
  }
}

TEST(ParameterSet, DesignExampleLoads) {
  const ParameterSet ps = parse_parameter_set(kValid, "test.yaml");
  EXPECT_EQ(ps.name, "thesis-4.4");
  EXPECT_EQ(ps.source, "test.yaml");
  EXPECT_EQ(ps.R, 0.5);
  EXPECT_EQ(ps.alpha, 0.5);
  EXPECT_EQ(ps.w[0], 0.5);
  EXPECT_EQ(ps.w[1], 0.5);
  EXPECT_EQ(ps.gamma[0], 0.3);
  EXPECT_EQ(ps.gamma[1], 0.3);
  EXPECT_EQ(ps.kb, 0.7072);
  EXPECT_EQ(ps.eta, 0.5);
  EXPECT_EQ(ps.iss_M, 0.1);
  EXPECT_EQ(ps.iss_Mdot, 0.0);
  EXPECT_EQ(ps.m1, 0.125);
  EXPECT_EQ(ps.m2, 0.02);
  EXPECT_EQ(ps.limits.v.lo, Vec2(-0.5, -0.5));
  EXPECT_EQ(ps.limits.v.hi, Vec2(0.5, 0.5));
  EXPECT_EQ(ps.limits.omega_lo, -0.15);
  EXPECT_EQ(ps.limits.omega_hi, 0.15);
  EXPECT_EQ(ps.rho_max, 8.0);
  EXPECT_EQ(ps.gamma_h, 16.0);  // default 2·rho_max
  ASSERT_EQ(ps.tags1.cols(), 2);
  ASSERT_EQ(ps.tags2.cols(), 2);
  EXPECT_EQ(ps.tags1.col(0), Vec2(0.2, 0.0));
  EXPECT_EQ(ps.tags1.col(1), Vec2(-0.2, 0.0));
  EXPECT_EQ(ps.tags2.col(1), Vec2(-0.2, 0.0));
  EXPECT_EQ(ps.range_noise.kind, NoiseModel::Kind::uniform);
  EXPECT_EQ(ps.range_noise.scale, 0.5);
}

TEST(ParameterSet, ConditionParamsAndLayoutPerRobot) {
  std::string text = with("gamma: [0.3, 0.3]", "gamma: [0.3, 0.2]");
  text = with("w: [0.5, 0.5]", "w: [0.25, 0.75]", text);
  text = with("tags2: [[0.2, 0.0], [-0.2, 0.0]]", "tags2: [[0.1, 0.1], [0.0, -0.3], [0.3, 0.0]]", text);
  const ParameterSet ps = parse_parameter_set(text, "test.yaml");
  const ConditionParams<double> c1 = ps.condition_params(0), c2 = ps.condition_params(1);
  EXPECT_EQ(c1.w, 0.25);
  EXPECT_EQ(c2.w, 0.75);
  EXPECT_EQ(c1.gamma, 0.3);
  EXPECT_EQ(c2.gamma, 0.2);
  for (const auto& c : {c1, c2}) {
    EXPECT_EQ(c.R, 0.5);
    EXPECT_EQ(c.alpha, 0.5);
    EXPECT_EQ(c.kb, 0.7072);
    EXPECT_EQ(c.eta, 0.5);
    EXPECT_EQ(c.M, 0.1);
    EXPECT_EQ(c.Mdot, 0.0);
    EXPECT_EQ(c.gamma_h, 16.0);
    EXPECT_EQ(c.m1, 0.125);
    EXPECT_EQ(c.m2, 0.02);
  }
  const TagLayout l1 = ps.layout_for(0), l2 = ps.layout_for(1);
  EXPECT_EQ(l1.self.cols(), 2);
  EXPECT_EQ(l1.other.cols(), 3);
  EXPECT_EQ(l2.self.cols(), 3);  // robot 2 sees its own tags first
  EXPECT_EQ(l2.other.cols(), 2);
  EXPECT_EQ(l2.self.col(1), Vec2(0.0, -0.3));
}

TEST(ParameterSet, OptionalKeysAndAlternatives) {
  // explicit gamma_h, no eta (default 0.5), no iss / moments (defaults), Gaussian noise, no name
  std::string text = with("  eta: 0.5\n", "  gamma_h: 12.5\n");
  text = with("  iss: {M: 0.1, Mdot: 0.0}\n", "", text);
  text = with("  moments: {m1: 0.125, m2: 0.02}\n", "", text);
  text = with("{kind: uniform, half_width: 0.5}", "{kind: gaussian, sigma: 0.1}", text);
  text = with("name: thesis-4.4\n", "", text);
  const ParameterSet ps = parse_parameter_set(text, "test.yaml");
  EXPECT_EQ(ps.gamma_h, 12.5);
  EXPECT_EQ(ps.eta, 0.5);
  EXPECT_EQ(ps.range_noise.kind, NoiseModel::Kind::gaussian);
  EXPECT_EQ(ps.range_noise.scale, 0.1);
  EXPECT_FALSE(ps.name.empty());
  const ParameterSet none = parse_parameter_set(with("{kind: uniform, half_width: 0.5}", "{kind: none}"), "t");
  EXPECT_EQ(none.range_noise.kind, NoiseModel::Kind::none);
  // Mdot may be negative (a shrinking ISS bound, Remark 3)
  EXPECT_EQ(parse_parameter_set(with("Mdot: 0.0", "Mdot: -0.2"), "t").iss_Mdot, -0.2);
}

// ------------------------------------------------------------------ bad inputs -----------------------------------

TEST(ParameterSetErrors, RadiusNotPositive) {
  expect_input_error(with("R: 0.5", "R: 0"), "safety.R");
  expect_input_error(with("R: 0.5", "R: -0.5"), "safety.R");
}

TEST(ParameterSetErrors, RadiusAsAString) { expect_input_error(with("R: 0.5", "R: half"), "safety.R"); }

TEST(ParameterSetErrors, RadiusNaN) { expect_input_error(with("R: 0.5", "R: .nan"), "safety.R", "finite"); }

TEST(ParameterSetErrors, AlphaInfinite) { expect_input_error(with("alpha: 0.5", "alpha: .inf"), "safety.alpha"); }

TEST(ParameterSetErrors, EtaMustBeInsideTheUnitInterval) {
  expect_input_error(with("eta: 0.5", "eta: 1"), "safety.eta");
  expect_input_error(with("eta: 0.5", "eta: 0"), "safety.eta");
}

TEST(ParameterSetErrors, SharesMustSumToOne) {
  expect_input_error(with("w: [0.5, 0.5]", "w: [0.6, 0.6]"), "safety.w");
  expect_input_error(with("w: [0.5, 0.5]", "w: [1.0, 0.0]"), "safety.w[1]");
  expect_input_error(with("w: [0.5, 0.5]", "w: [0.5, 0.25, 0.25]"), "safety.w");
}

TEST(ParameterSetErrors, VelocityBoxWithLoAboveHi) {
  expect_input_error(with("v_box: [[-0.5, 0.5], [-0.5, 0.5]]", "v_box: [[0.5, -0.5], [-0.5, 0.5]]"), "inputs.v_box[0]");
  expect_input_error(with("v_box: [[-0.5, 0.5], [-0.5, 0.5]]", "v_box: [[-0.5, 0.5], [0.1, 0.1]]"), "inputs.v_box[1]");
  expect_input_error(with("omega: [-0.15, 0.15]", "omega: [0.15, -0.15]"), "inputs.omega");
}

TEST(ParameterSetErrors, DuplicateTags) {
  expect_input_error(with("tags1: [[0.2, 0.0], [-0.2, 0.0]]", "tags1: [[0.2, 0.0], [0.2, 0.0]]"), "sensors.tags1[1]");
}

TEST(ParameterSetErrors, TooManyOrNoTags) {
  expect_input_error(with("tags2: [[0.2, 0.0], [-0.2, 0.0]]",
                          "tags2: [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 0], [6, 0], [7, 0], [8, 0]]"),
                     "sensors.tags2");
  expect_input_error(with("tags2: [[0.2, 0.0], [-0.2, 0.0]]", "tags2: []"), "sensors.tags2");
}

TEST(ParameterSetErrors, UnknownKey) {
  expect_input_error(with("R: 0.5", "Rr: 0.5"), "safety.Rr", "unknown key");
  expect_input_error(with("domain:", "domian: {rho_max: 8}\ndomain:"), "domian");
}

TEST(ParameterSetErrors, MissingSensorsSection) {
  const std::string text = kValid.substr(0, kValid.find("sensors:"));
  expect_input_error(text, "sensors");
}

TEST(ParameterSetErrors, MissingOrEmptySections) {
  // a missing mapping must be reported as such, not leak yaml-cpp's InvalidNode
  const auto a = kValid.find("safety:"), b = kValid.find("inputs:");
  expect_input_error(kValid.substr(0, a) + kValid.substr(b), "safety");
  const std::string no_body = kValid.substr(0, kValid.find("sensors:")) + "sensors:\n";
  expect_input_error(no_body, "sensors");  // present but null
  expect_input_error(with("  range_noise: {kind: uniform, half_width: 0.5}\n", ""), "sensors.range_noise");
  expect_input_error(with("domain:\n  rho_max: 8.0\n", ""), "domain");
}

TEST(ParameterSetErrors, MissingRequiredKey) { expect_input_error(with("  kb: 0.7072\n", ""), "safety.kb"); }

TEST(ParameterSetErrors, UnknownNoiseKind) {
  expect_input_error(with("{kind: uniform, half_width: 0.5}", "{kind: laplace, half_width: 0.5}"),
                     "sensors.range_noise.kind");
  expect_input_error(with("{kind: uniform, half_width: 0.5}", "{kind: uniform, sigma: 0.5}"),
                     "sensors.range_noise.sigma");
}

TEST(ParameterSetErrors, MomentsViolateJensen) {
  expect_input_error(with("{m1: 0.125, m2: 0.02}", "{m1: 0.2, m2: 0.02}"), "safety.moments.m2");
}

TEST(ParameterSetErrors, DomainMustContainTheSafetyCircle) {
  expect_input_error(with("rho_max: 8.0", "rho_max: 1.0"), "domain.rho_max");
}

TEST(ParameterSetErrors, NotAMappingOrNotYaml) {
  try {
    parse_parameter_set("- just\n- a list\n", "test.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "test.yaml");
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos);
  }
  try {
    parse_parameter_set("safety: [unclosed\n", "test.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "test.yaml");
    EXPECT_NE(std::string(e.what()).find("line"), std::string::npos) << e.what();
  }
}

}  // namespace
