// parameter_schema.hpp: the one table of parameter-set keys. docs/parameters.md renders it row by row; the
// writer round-trips every bundled set; every range is enforced at both ends; the defaults it states are the
// values loading gives; derived magnitudes are bounded.
#include "relsafe/sim/parameter_schema.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "relsafe/sim/input_error.hpp"
#include "relsafe/testing/bundled.hpp"

namespace {
using namespace relsafe;

/// The row docs/parameters.md must hold for `k` (the rendering rule of its "Keys" table).
std::string docs_row(const ParameterKey& k) {
  std::string range = "free text";
  if (k.shape != ParameterShape::text) range = describe_range(k.range).substr(std::string("a number ").size());
  if (k.shape == ParameterShape::noise) range = "scale " + range;
  if (!k.constraint.empty()) range += "; " + std::string(k.constraint);
  std::string presence = "required";
  if (k.presence == ParameterPresence::optional) presence = fmt::format("{}", k.default_text);
  if (k.presence == ParameterPresence::with_group)
    presence = fmt::format("{} (required in `{}`)", k.default_text, k.key.substr(0, k.key.rfind('.')));
  return fmt::format("| `{}` | {} | {} | {} | {} | {} |", k.key, parameter_shape_name(k.shape),
                     k.unit.empty() ? "-" : k.unit, range, presence, k.meaning);
}

TEST(ParameterSchema, DocsTableHasEveryKeyAsTheSchemaSaysIt) {
  std::string path = relsafe::testing::source_dir();
  path.append("/docs/parameters.md");
  const std::string docs = relsafe::testing::read_file(path);
  ASSERT_FALSE(docs.empty());
  for (const ParameterKey& k : parameter_schema())
    EXPECT_NE(docs.find(docs_row(k) + "\n"), std::string::npos) << "docs/parameters.md lacks the row\n" << docs_row(k);
}

TEST(ParameterSchema, KeysAreUniqueAndFindable) {
  for (const ParameterKey& k : parameter_schema()) {
    EXPECT_EQ(find_parameter_key(k.key), &k);
    EXPECT_FALSE(k.meaning.empty()) << k.key;
    EXPECT_EQ(k.presence == ParameterPresence::required, k.default_text.empty()) << k.key;
  }
  EXPECT_EQ(find_parameter_key("safety.r"), nullptr);
}

TEST(ParameterSchema, WriterRoundTripsEveryBundledSet) {
  for (const char* name : {"example1", "thesis-4.4", "thesis-5.2", "thesis-remark3"}) {
    SCOPED_TRACE(name);
    ParameterSet ps = relsafe::testing::bundled(name);
    ps.name = "a name: with \"quotes\", # and \\ backslash";
    const ParameterSet back = parse_parameter_set(parameter_set_yaml_text(ps), "round-trip");
    for (const ParameterKey& k : parameter_schema()) {
      const ParameterValue a = k.get(ps), b = k.get(back);
      EXPECT_EQ(a.text, b.text) << k.key;
      EXPECT_EQ(a.numbers, b.numbers) << k.key;
    }
  }
}

TEST(ParameterSchema, StatedDefaultsAreTheLoadedValues) {
  // thesis-4.4 without its optional keys
  std::string text = relsafe::testing::read_file(relsafe::testing::example_path("params/thesis-4.4.yaml"));
  for (const char* line :
       {"  eta: 0.5\n", "  iss: {M: 0.1, Mdot: 0.0}\n", "  moments: {m1: 0.125, m2: 0.02}\n",
        "description: Simulation parameters of thesis §4.4 (bounded noise)\n", "name: thesis-4.4\n"}) {
    const auto at = text.find(line);
    ASSERT_NE(at, std::string::npos) << line;
    text.erase(at, std::string(line).size());
  }
  const ParameterSet ps = parse_parameter_set(text, "defaults");
  for (const ParameterKey& k : parameter_schema()) {
    if (k.presence == ParameterPresence::required) continue;
    SCOPED_TRACE(std::string(k.key));
    const ParameterValue v = k.get(ps);
    if (k.key == "safety.gamma_h") EXPECT_EQ(v.numbers.at(0), 2 * ps.rho_max);
    else if (k.key == "description") EXPECT_EQ(v.text, "");
    else if (k.shape == ParameterShape::text) EXPECT_EQ(v.text, k.default_text);
    else EXPECT_EQ(v.numbers.at(0), std::stod(std::string(k.default_text)));
  }
}

/// A number just outside `r` below (above_hi = false) or above it.
double outside(const ParameterRange& r, bool above) {
  if (above) return r.hi_open ? r.hi : r.hi + std::max(1.0, std::abs(r.hi));
  return r.lo_open ? r.lo : r.lo - std::max(1.0, std::abs(r.lo));
}

TEST(ParameterSchema, EveryRangeIsEnforcedAtBothEnds) {
  const ParameterSet base = relsafe::testing::bundled("thesis-4.4");
  for (const ParameterKey& k : parameter_schema()) {
    if (k.shape == ParameterShape::text) continue;
    for (const bool above : {false, true}) {
      SCOPED_TRACE(fmt::format("{} {}", k.key, above ? "above" : "below"));
      ParameterSet ps = base;
      ParameterValue v = k.get(ps);
      ASSERT_FALSE(v.numbers.empty());
      v.numbers.front() = outside(k.range, above);
      k.set(ps, v);
      try {
        parse_parameter_set(parameter_set_yaml_text(ps), "range.yaml");
        ADD_FAILURE() << "accepted " << v.numbers.front();
      } catch (const InputError& e) {
        EXPECT_EQ(e.key().rfind(std::string(k.key), 0), 0u) << e.what();
        EXPECT_NE(std::string(e.what()).find(describe_range(k.range).substr(0, 10)), std::string::npos) << e.what();
      }
    }
  }
}

TEST(ParameterSchema, DerivedMagnitudesAreBoundedAndNamed) {
  ParameterSet ps = relsafe::testing::bundled("thesis-4.4");
  EXPECT_NO_THROW(check_derived_magnitudes(ps));
  for (const auto& d : derived_magnitudes(ps)) EXPECT_LT(std::abs(d.value), 1e6) << d.formula;
  // each key inside its range, the product beyond the bound: alpha * gamma_h * M^2 = 1e4 * 1e5 * 1e8
  ps.alpha = 1e4;
  ps.gamma_h = 1e5;
  ps.iss_M = 1e4;
  try {
    check_derived_magnitudes(ps);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.key().find("safety.iss.M"), std::string::npos) << e.what();
  }
  // a set built in code with a non-finite derived value
  ParameterSet huge = relsafe::testing::bundled("thesis-4.4");
  huge.rho_max = 1e308;
  EXPECT_THROW(check_derived_magnitudes(huge), InputError);
  huge = relsafe::testing::bundled("thesis-4.4");
  huge.eta = 1e-300;
  EXPECT_THROW(check_derived_magnitudes(huge), InputError);
}

TEST(ParameterSchema, OverflowingValuesOfTheHostileInputReportAreRefusedByKey) {
  const std::string text = relsafe::testing::read_file(relsafe::testing::example_path("params/thesis-4.4.yaml"));
  auto key_of = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    try {
      parse_parameter_set(t, "p.yaml");
    } catch (const InputError& e) {
      return e.key();
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(key_of("rho_max: 8.0", "rho_max: 1e308"), "domain.rho_max");
  EXPECT_EQ(key_of("kb: 0.7072", "kb: 1e300"), "safety.kb");
  EXPECT_EQ(key_of("alpha: 0.5", "alpha: 1e300"), "safety.alpha");
  EXPECT_EQ(key_of("R: 0.5", "R: 1e300"), "safety.R");
  EXPECT_EQ(key_of("half_width: 0.5", "half_width: 1e300"), "sensors.range_noise.half_width");
  EXPECT_EQ(key_of("[[0.2, 0.0], [-0.2, 0.0]]", "[[1e300, 0.0], [-0.2, 0.0]]"), "sensors.tags1[0][0]");
  EXPECT_NE(key_of("eta: 0.5", "eta: 1e-300").find("safety.eta"), std::string::npos);
}

}  // namespace
