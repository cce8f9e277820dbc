// The certificate (certify/certificate.hpp): verdicts per claim, identical for any thread count, the
// exit status rule, and the JSON schema's fields.
#include "relsafe/certify/certificate.hpp"

#include <gtest/gtest.h>

#include "certify_test_support.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/parameter_schema.hpp"

#include <algorithm>
#include <atomic>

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
  const Certificate c = certify_parameter_set(bundled("example1"), "example1.yaml", quick({"cor1.boundary", "prop2.boundary"}, 1));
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

TEST(Certificate, UnknownClaimIdIsBadInput) {
  EXPECT_THROW(certify_parameter_set(bundled("example1"), "x", quick({"prop3.boundary"}, 1)), InputError);
}

}  // namespace
}  // namespace relsafe::certify
