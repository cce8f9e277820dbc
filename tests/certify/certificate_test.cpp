// The certificate (certify/certificate.hpp): verdicts per claim, identical for any thread count, the
// exit status rule, and the JSON schema's fields.
#include "relsafe/certify/certificate.hpp"

#include <gtest/gtest.h>

#include "certify_test_support.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/parameter_schema.hpp"

#include <CGAL/Gmpq.h>
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

namespace relsafe::certify {
namespace {

using namespace relsafe::certify::test_support;

TEST(Certificate, ExitStatusRule) {
  Certificate c;
  c.entries.resize(2);
  c.entries[0].status = ProofStatus::proved;
  c.entries[1].status = ProofStatus::proved;
  EXPECT_EQ(c.exit_status(), 0);
  c.entries[1].status = ProofStatus::unknown;
  EXPECT_EQ(c.exit_status(), 3);
  c.entries[0].status = ProofStatus::falsified;
  EXPECT_EQ(c.exit_status(), 1);
}

TEST(Certificate, AStopFlagSetBeforehandDecidesNoClaim) {
  std::atomic<bool> stop{true};
  CertifyOptions o = quick({"assumption.kb_ball", "cor1.boundary"}, 2);
  o.stop = &stop;
  const Certificate c = certify_parameter_set(bundled("example1"), "example1.yaml", o);
  for (const CertificateEntry& e : c.entries) {
    EXPECT_EQ(e.status, ProofStatus::unknown);
    EXPECT_TRUE(e.method.empty()) << e.id;
  }
  stop = false;
  EXPECT_EQ(certify_parameter_set(bundled("example1"), "example1.yaml", o).count(ProofStatus::unknown), 0);
}

TEST(Certificate, JsonHasTheDocumentedFields) {
  const Certificate c =
      certify_parameter_set(bundled("example1"), "example1.yaml", quick({"cor1.boundary", "prop2.boundary"}, 1));
  const nlohmann::json j = to_json(c);
  EXPECT_EQ(j["schema"], kCertificateSchema);
  EXPECT_EQ(j["tool"]["name"], "relsafe");
  EXPECT_EQ(j["parameter_set"]["safety"]["R"], 0.5);
  // every key of the parameter schema is listed, at its dotted place
  for (const ParameterKey& k : parameter_schema()) {
    std::string pointer = "/parameter_set/" + std::string(k.key);
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    EXPECT_TRUE(j.contains(nlohmann::json::json_pointer(pointer))) << k.key;
  }
  EXPECT_EQ(j["parameter_set"]["sensors"]["tags1"].size(), 2u);
  EXPECT_EQ(j["options"]["seed"], 1);
  ASSERT_EQ(j["claims"].size(), 2u);
  for (const auto& e : j["claims"])
    for (const char* key : {"id", "status", "method", "margin", "witness", "coverage", "seconds"})
      EXPECT_TRUE(e.contains(key)) << key;
  EXPECT_EQ(j["claims"][0]["status"], "falsified");
  EXPECT_EQ(j["claims"][0]["witness"]["p_hat"].get<std::string>().empty(), false);
  EXPECT_EQ(j["summary"]["exit_status"], 1);
  const std::string md = to_markdown(c, "");
  EXPECT_NE(md.find("cor1.boundary"), std::string::npos);
  EXPECT_NE(md.find("falsified"), std::string::npos);
}

/// "(x, y)" → {x, y} as the strings between the parentheses.
std::pair<std::string, std::string> point_texts(const std::string& s) {
  const auto comma = s.find(", ");
  EXPECT_TRUE(s.size() > 4 && s.front() == '(' && s.back() == ')' && comma != std::string::npos) << s;
  return {s.substr(1, comma - 1), s.substr(comma + 2, s.size() - comma - 3)};
}

TEST(Certificate, WitnessesReadInDecimalsAndAgreeWithTheExactRationals) {
  // Example 1's Corollary 1 counterexample: the report prints decimals, certificate.json keeps both.
  const Certificate c =
      certify_parameter_set(bundled("example1"), "example1.yaml", quick({"cor1.boundary", "cor1.everywhere"}, 1));
  const std::string md = to_markdown(c, "");
  const nlohmann::json j = to_json(c);
  for (std::size_t i = 0; i < c.entries.size(); ++i) {
    const CertificateEntry& e = c.entries[i];
    ASSERT_EQ(e.status, ProofStatus::falsified) << e.id;
    ASSERT_EQ(e.witness_decimal.size(), e.witness.size());
    ASSERT_FALSE(e.witness.empty());
    for (std::size_t k = 0; k < e.witness.size(); ++k) {
      EXPECT_EQ(e.witness[k].first, e.witness_decimal[k].first);
      const auto [qx, qy] = point_texts(e.witness[k].second);
      const auto [dx, dy] = point_texts(e.witness_decimal[k].second);
      for (const auto& [q, d] : {std::pair{qx, dx}, std::pair{qy, dy}}) {
        EXPECT_EQ(d.find('/'), std::string::npos) << d;
        const double exact = CGAL::to_double(CGAL::Gmpq(q));
        EXPECT_NEAR(std::stod(d), exact, 1e-8 * (1.0 + std::abs(exact))) << e.id << " " << q << " vs " << d;
      }
      EXPECT_NE(md.find(fmt::format("`{} = {}`", e.witness_decimal[k].first, e.witness_decimal[k].second)),
                std::string::npos);
      EXPECT_EQ(j["claims"][i]["witness"][e.witness[k].first], e.witness[k].second);
      EXPECT_EQ(j["claims"][i]["witness_decimal"][e.witness[k].first], e.witness_decimal[k].second);
    }
  }
  // no rational with a long denominator in the report's witness lines and tables
  std::istringstream lines(md);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("- witness", 0) == 0 || line.rfind("| ", 0) == 0) {
      const auto slash = line.find('/');
      if (slash == std::string::npos || line.find("certificate.json") != std::string::npos) continue;
      EXPECT_FALSE(std::isdigit(static_cast<unsigned char>(line[slash + 1])) &&
                   std::isdigit(static_cast<unsigned char>(line[slash - 1])))
          << line;
    }
}

TEST(Certificate, UnknownClaimIdIsBadInput) {
  EXPECT_THROW(certify_parameter_set(bundled("example1"), "x", quick({"prop3.boundary"}, 1)), InputError);
}

}  // namespace
}  // namespace relsafe::certify

namespace relsafe::certify {
namespace {

using namespace relsafe::certify::test_support;

TEST(SampledCertificate, ProvesAShortHoldAndReportsHowLongInputsMayBeHeld) {
  // Proposition 1 on thesis-4.4 held for 0.1 s <= 1/(2 alpha) = 1 s: proved by the closed form (the share
  // lemma at 1/(2 alpha) is prop1.everywhere divided by alpha, proved with its attained margin); a planted
  // 40 s hold is falsified with a witness (tau, configuration) checked exactly.
  ParameterSet ps = bundled("thesis-4.4");
  ps.Ts = 0.1;
  // A small box budget: the closed form is confirmed by the attained-margin proof whatever the budget, and the
  // bisection's steps beyond it are unprovable (each would spend its whole budget).
  CertifyOptions opt = quick({"prop1.sampled"}, 1);
  opt.max_boxes = 20000;
  const Certificate c = certify_parameter_set(ps, "thesis-4.4.yaml", opt);
  ASSERT_EQ(c.entries.size(), 1u);
  const CertificateEntry& e = c.entries[0];
  EXPECT_EQ(e.status, ProofStatus::proved) << e.method << " " << e.note;
  ASSERT_TRUE(e.hold_time.has_value());
  EXPECT_TRUE(e.hold_time->closed_form_confirmed);
  EXPECT_DOUBLE_EQ(e.hold_time->closed_form, 1.0 / (2.0 * ps.alpha));
  EXPECT_GE(e.hold_time->largest_proved, e.hold_time->closed_form);
  EXPECT_GT(e.hold_time->smallest_unproved, e.hold_time->largest_proved);
  const nlohmann::json j = to_json(c);
  EXPECT_EQ(j["claims"][0]["hold_time"]["largest_proved"], e.hold_time->largest_proved);
  EXPECT_NE(to_markdown(c, "").find("Safety between samples"), std::string::npos);

  ps.Ts = 40.0;
  const Certificate f = certify_parameter_set(ps, "thesis-4.4.yaml", opt);
  const CertificateEntry& g = f.entries[0];
  ASSERT_EQ(g.status, ProofStatus::falsified) << g.method;
  ASSERT_TRUE(g.exact.has_value());
  EXPECT_TRUE(g.exact->counterexample());
  const auto tau = std::find_if(g.witness_decimal.begin(), g.witness_decimal.end(),
                                [](const auto& kv) { return kv.first == "tau"; });
  ASSERT_NE(tau, g.witness_decimal.end());
  EXPECT_LE(std::stod(tau->second), 40.0);
  // A hold proved safe is shorter than one falsified.
  EXPECT_LT(g.hold_time->largest_proved, 40.0);
  EXPECT_GE(g.hold_time->largest_proved, g.hold_time->closed_form);
}

TEST(SampledCertificate, AShareLemmaPassStoppedByTheClockIsReportedAsSuch) {
  // The share lemmas' passes run under the claim's share of the wall-clock budget. When it binds, the hold
  // time's bisection and the box count depend on the machine's speed: the entry must not read "complete"
  // (it did, and the proof files of two runs then differed in their box counts).
  CertifyOptions opt = quick({"prop2.sampled"}, 1);
  opt.budget_seconds = 0.02;
  const Certificate c = certify_parameter_set(bundled("thesis-4.4"), "thesis-4.4.yaml", opt);
  ASSERT_EQ(c.entries.size(), 1u);
  const CertificateEntry& e = c.entries[0];
  EXPECT_EQ(e.stopped_by, "time budget") << e.method << " " << e.note;
  EXPECT_NE(e.note.find("the time budget stopped a share-lemma pass"), std::string::npos) << e.note;
  // With a budget that does not bind, the same claim ends by its box budgets, the same whatever the clock.
  opt.budget_seconds = 3600;
  opt.max_boxes = 20000;
  const Certificate d = certify_parameter_set(bundled("thesis-4.4"), "thesis-4.4.yaml", opt);
  EXPECT_NE(d.entries.at(0).stopped_by, "time budget") << d.entries.at(0).note;
}

}  // namespace
}  // namespace relsafe::certify

namespace relsafe::certify {
namespace {

using namespace relsafe::certify::test_support;

TEST(ActivationCertificate, ReportsTheSmallestSafeActivationRangeConfirmedByTheProver) {
  // thesis-4.4: r* = 2R + eps + 2 s Ts = 1 + 0.5 + 2 sqrt(0.5) 0.25 = 1.854 m <= r_act = 2 m: proved by the closed
  // form with a positive margin; the prover proves the claim at r* + 1 cm, the witness search breaks it at r* - 1 cm.
  const ParameterSet ps = bundled("thesis-4.4");
  const Certificate c = certify_parameter_set(ps, "thesis-4.4.yaml", quick({"activation.range"}, 1));
  ASSERT_EQ(c.entries.size(), 1u);
  const CertificateEntry& e = c.entries[0];
  EXPECT_EQ(e.status, ProofStatus::proved) << e.method << " " << e.note;
  ASSERT_TRUE(e.activation.has_value());
  EXPECT_NEAR(e.activation->smallest_safe, 1.0 + 0.5 + 0.5 * std::sqrt(0.5), 1e-12);
  EXPECT_TRUE(e.activation->holds);
  EXPECT_EQ(e.activation->above, ProofStatus::proved);
  EXPECT_EQ(e.activation->below, ProofStatus::falsified);
  ASSERT_TRUE(e.margin.has_value());
  EXPECT_GT(*e.margin, 0.0);
  const nlohmann::json j = to_json(c);
  EXPECT_EQ(j["claims"][0]["activation"]["smallest_safe"], e.activation->smallest_safe);
  EXPECT_NE(to_markdown(c, "").find("Activation range"), std::string::npos);

  // A planted activation range just above 2R is falsified with a witness checked exactly.
  ParameterSet close = ps;
  close.activation_range = 2.0 * ps.R + 0.01;
  const CertificateEntry f = certify_parameter_set(close, "planted.yaml", quick({"activation.range"}, 1)).entries.at(0);
  EXPECT_EQ(f.status, ProofStatus::falsified) << f.method;
  ASSERT_TRUE(f.exact.has_value());
  EXPECT_TRUE(f.exact->counterexample());
  EXPECT_FALSE(f.activation->holds);

  // Exactly at r* (example1: 1 + 0.5 + 2 * 1 * 0.25 = 2 m) the closed form proves it with the margin attained.
  const CertificateEntry g =
      certify_parameter_set(bundled("example1"), "example1.yaml", quick({"activation.range"}, 1)).entries.at(0);
  EXPECT_EQ(g.status, ProofStatus::proved) << g.method << " " << g.note;
  EXPECT_EQ(g.activation->smallest_safe, 2.0);
  EXPECT_EQ(*g.margin, 0.0);
}

}  // namespace
}  // namespace relsafe::certify
