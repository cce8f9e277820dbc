// Assumption checks (certify/assumptions.hpp), decided exactly.
#include "relsafe/certify/assumptions.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <unistd.h>  // getpid

#include "relsafe/sim/input_error.hpp"
#include "relsafe/testing/bundled.hpp"

namespace relsafe::certify {
namespace {

using relsafe::testing::bundled;

TEST(Assumptions, ExactDecimals) {
  EXPECT_EQ(exact_decimal("0.3"), "3/10");
  EXPECT_EQ(exact_decimal("-1.5e-2"), "-3/200");
  EXPECT_EQ(exact_decimal("2"), "2");
  EXPECT_EQ(exact_decimal("1.25E1"), "25/2");
  EXPECT_THROW(exact_decimal("0.3x"), std::invalid_argument);
  EXPECT_THROW(exact_decimal(""), std::invalid_argument);
  EXPECT_THROW(exact_decimal("1e"), std::invalid_argument);
}

TEST(Assumptions, WeightsAreReadAsTheDecimalsWritten) {
  ParameterSet ps = bundled("thesis-4.4");
  EXPECT_TRUE(check_weights(ps).holds);
  ps.w_text = {"0.3", "0.7"};  // their doubles do not sum to 1 exactly; the decimals do
  EXPECT_TRUE(check_weights(ps).holds);
  ps.w_text = {"0.5", "0.6"};
  const AssumptionResult r = check_weights(ps);
  EXPECT_FALSE(r.holds);
  EXPECT_LT(r.margin, 0.0);
  ASSERT_EQ(r.witness.size(), 3u);
  EXPECT_EQ(r.witness[2].second, "11/10");
}

TEST(Assumptions, LenientLoadingLetsTheWeightsBeDecided) {
  const std::string text =
      "name: bad-shares\nsafety: {R: 0.5, alpha: 0.5, w: [0.5, 0.6], gamma: [0.3, 0.3], kb: 0.7072}\n"
      "inputs: {v_box: [[-0.5, 0.5], [-0.5, 0.5]], omega: [-0.15, 0.15]}\ndomain: {rho_max: 8.0}\n"
      "sensors: {tags1: [[0.2, 0.0], [-0.2, 0.0]], tags2: [[0.2, 0.0], [-0.2, 0.0]], range_noise: {kind: uniform, half_width: 0.5}}\n";
  EXPECT_THROW(parse_parameter_set(text, "bad.yaml"), InputError);
  const std::string path = ::testing::TempDir() + "/relsafe_bad_shares_" + std::to_string(::getpid()) + ".yaml";
  { std::ofstream(path) << text; }
  EXPECT_THROW(load_parameter_set(path), InputError);
  const ParameterSet ps = load_parameter_set(path, {}, ParameterSetChecks{.weights_sum_to_one = false});
  EXPECT_FALSE(check_weights(ps).holds);
  std::remove(path.c_str());
}

TEST(Assumptions, KbBall) {
  ParameterSet ps = bundled("thesis-4.4");
  const AssumptionResult ok = check_kb_ball(ps);
  EXPECT_TRUE(ok.holds);  // corner norm 0.70711 <= 0.7072
  EXPECT_GT(ok.margin, 0.0);
  ps.kb = 0.7071;  // just below the corner's norm
  const AssumptionResult bad = check_kb_ball(ps);
  EXPECT_FALSE(bad.holds);
  EXPECT_EQ(bad.witness.size(), 3u * 4u);  // all four corners fail
}

}  // namespace
}  // namespace relsafe::certify
