// Proof files of the exact methods (docs/certify.md, "Proofs anyone can check"): assumption.*, thm6.markov, the
// exact multipliers of the `*.decrease` claims, activation.range's closed form and the `.sampled` share lemmas
// (embedded, or a sibling file of the same directory). Each is written by the certificate, accepted by the independent
// checker, and rejected — the altered or missing piece named — once a number is changed or an item removed.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <gmpxx.h>

#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "certify_test_support.hpp"
#include "relsafe/certify/markov_margin.hpp"
#include "relsafe/certify/proof_export.hpp"
#include "relsafe/proofcheck/proof_check.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/verify/markov.hpp"

namespace relsafe::certify {
namespace {

using test_support::bundled;

struct Proofs {
  Certificate cert;
  nlohmann::json file(const std::string& id) const {
    for (const CertificateEntry& e : cert.entries)
      if (e.id == id) return proof_json(cert, e);
    ADD_FAILURE() << "no entry " << id;
    return {};
  }
  const CertificateEntry& entry(const std::string& id) const {
    for (const CertificateEntry& e : cert.entries)
      if (e.id == id) return e;
    throw std::runtime_error("no entry " + id);
  }
};

Proofs certified(const std::string& set, std::vector<std::string> claims) {
  CertifyOptions opt = test_support::quick(std::move(claims), 1);
  opt.record_proofs = true;
  return {certify_parameter_set(bundled(set), set + ".yaml", opt)};
}

proofcheck::ProofCheck checked_after(nlohmann::json j, const std::function<void(nlohmann::json&)>& edit) {
  edit(j);
  return proofcheck::check_proof(j, "edited.json");
}
void expect_rejected(const proofcheck::ProofCheck& c, const std::string& piece) {
  EXPECT_EQ(c.verdict, proofcheck::ProofVerdict::rejected);
  EXPECT_EQ(c.reason.rfind(piece, 0), 0u) << "expected the reason to start with '" << piece << "': " << c.reason;
}

class ExactProofFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    t44 = new Proofs(certified("thesis-4.4", {"assumption.kb_ball", "assumption.weights", "thm6.markov",
                                              "thm5.decrease", "lipschitz.linear", "prop1.everywhere"}));
    remark3 = new Proofs(certified("thesis-remark3", {"thm5_decay.decrease"}));
  }
  static void TearDownTestSuite() {
    delete t44;
    delete remark3;
  }
  static inline Proofs* t44 = nullptr;
  static inline Proofs* remark3 = nullptr;
};

TEST_F(ExactProofFiles, AreCheckableAndValidWithTheCertificatesMargin) {
  for (const auto& [p, id, method] :
       {std::tuple{t44, "assumption.kb_ball", "assumption"}, std::tuple{t44, "assumption.weights", "assumption"},
        std::tuple{t44, "thm6.markov", "markov"}, std::tuple{t44, "thm5.decrease", "exact-multipliers"},
        std::tuple{remark3, "thm5_decay.decrease", "exact-multipliers"},
        std::tuple{t44, "lipschitz.linear", "attained-margin"},
        std::tuple{t44, "prop1.everywhere", "attained-margin"}}) {
    SCOPED_TRACE(id);
    const CertificateEntry& e = p->entry(id);
    ASSERT_EQ(e.status, ProofStatus::proved) << e.note;
    const nlohmann::json j = p->file(id);
    EXPECT_EQ(j["checkable"], true);
    EXPECT_EQ(j["method"], method);
    const proofcheck::ProofCheck c = proofcheck::check_proof(j, std::string(id) + ".json");
    ASSERT_EQ(c.verdict, proofcheck::ProofVerdict::valid) << c.reason;
    ASSERT_TRUE(c.margin.has_value());
    ASSERT_TRUE(e.margin.has_value());
    // the certificate's margin (a double) is at most the one the file establishes, exactly
    EXPECT_LE(mpq_class(*e.margin), mpq_class(*c.margin)) << *c.margin;
  }
}

TEST_F(ExactProofFiles, TheCornersOfUadAreEachChecked) {
  const nlohmann::json j = t44->file("assumption.kb_ball");
  ASSERT_EQ(j["corners"].size(), 4u);
  expect_rejected(checked_after(j, [](auto& k) { k["corners"].erase(3); }), "corner 3: missing");
  expect_rejected(checked_after(j, [](auto& k) { k["corners"][2]["norm2"] = "1/3"; }), "corner 2: the recorded");
  expect_rejected(checked_after(j, [](auto& k) { k["corners"][1]["v"][0] = "1/7"; }), "corner 1: not the box's corner");
  expect_rejected(checked_after(j, [](auto& k) { k["inputs"]["kb"] = "1/2"; }), "kb2:");
  expect_rejected(checked_after(j,
                                [](auto& k) {
                                  k["inputs"]["kb"] = "1/2";
                                  k["kb2"] = "1/4";
                                }),
                  "corner 0: |v|^2 =");
  expect_rejected(checked_after(j, [](auto& k) { k["margin"] = "1"; }), "margin:");
  nlohmann::json extra = j;
  extra["corners"].push_back(extra["corners"][0]);
  expect_rejected(proofcheck::check_proof(extra, "x.json"), "corners: 5 recorded");
}

TEST_F(ExactProofFiles, TheWeightsMustSumToOneExactly) {
  const nlohmann::json j = t44->file("assumption.weights");
  EXPECT_EQ(j["inputs"]["w1"], "1/2");
  EXPECT_EQ(j["sum"], "1");
  expect_rejected(checked_after(j, [](auto& k) { k["inputs"]["w2"] = "51/100"; }), "sum: the recorded");
  expect_rejected(checked_after(j,
                                [](auto& k) {
                                  k["inputs"]["w2"] = "51/100";
                                  k["sum"] = "101/100";
                                }),
                  "sum: w1 + w2 = 101/100, not 1");
}

TEST_F(ExactProofFiles, MarkovsStepIsRecomputedAndTheThresholdBracketed) {
  const nlohmann::json j = t44->file("thm6.markov");
  const double lo = std::stod(j["r_threshold"]["lo"].get<std::string>()),
               hi = std::stod(j["r_threshold"]["hi"].get<std::string>());
  EXPECT_LE(lo, hi);
  EXPECT_LT(hi - lo, 1e-12);  // a few doubles apart
  expect_rejected(checked_after(j, [](auto& k) { k["expected_gamma1"] = "1/3"; }), "expected_gamma1:");
  expect_rejected(checked_after(j, [](auto& k) { k["z_star"] = "1/3"; }), "z_star:");
  expect_rejected(checked_after(j, [](auto& k) { k["constants"]["condition"]["eta"] = "1/3"; }), "z_star:");
  expect_rejected(checked_after(j,
                                [hi](auto& k) {
                                  k["r_threshold"]["lo"] = fmt::format("{:a}", 2 * hi);
                                  k["r_threshold"]["hi"] = fmt::format("{:a}", 2 * hi);
                                }),
                  "r_threshold: Gamma1(lo) > z*");
  expect_rejected(checked_after(j, [lo](auto& k) { k["r_threshold"]["hi"] = fmt::format("{:a}", 0.5 * lo); }),
                  "r_threshold:");
  expect_rejected(checked_after(j, [](auto& k) { k["worst_case"]["sup_at_r_lo"] = "0"; }), "worst_case:");
  expect_rejected(checked_after(j, [](auto& k) { k["margin"] = "1/4"; }), "margin:");
  expect_rejected(checked_after(j, [](auto& k) { k["constants"]["condition"]["m2"] = "0"; }), "moments:");
  // a key removed is bad input, named (exit 2 in the CLI), never a verdict
  EXPECT_THROW(proofcheck::check_proof(
                   [&] {
                     nlohmann::json k = j;
                     k.erase("z_star");
                     return k;
                   }(),
                   "x.json"),
               InputError);
}

TEST_F(ExactProofFiles, TheMultipliersIdentityIsCheckedOverPolynomials) {
  for (const Proofs* p : {t44, remark3}) {
    const std::string id = p == t44 ? "thm5.decrease" : "thm5_decay.decrease";
    SCOPED_TRACE(id);
    const nlohmann::json j = p->file(id);
    ASSERT_EQ(j["multipliers"].size(), 2u);
    EXPECT_EQ(j["multipliers"][0]["lambda"], "2");
    expect_rejected(checked_after(j, [](auto& k) { k["multipliers"][1]["lambda"] = "3"; }), "remainder:");
    expect_rejected(checked_after(j, [](auto& k) { k["multipliers"].erase(0); }), "remainder:");
    expect_rejected(checked_after(j, [](auto& k) { k["multipliers"][0]["lambda"] = "-2"; }), "multiplier 0");
    expect_rejected(checked_after(j, [](auto& k) { k["multipliers"][0]["hypothesis_name"] = "x"; }), "multiplier 0");
    expect_rejected(checked_after(j, [](auto& k) { k["multipliers"][0]["hypothesis"] = 17; }), "multiplier 0");
    expect_rejected(checked_after(j, [](auto& k) { k["remainder"]["B"] = "1/1000"; }), "remainder:");
    expect_rejected(checked_after(j, [](auto& k) { k["remainder_max"] = "-1"; }), "remainder_max:");
    expect_rejected(checked_after(j, [](auto& k) { k["margin"] = "1"; }), "margin:");
    const int disc = j["disc_hypothesis"].get<int>();
    const int other = j["multipliers"][0]["hypothesis"].get<int>();
    ASSERT_NE(disc, other);
    expect_rejected(checked_after(j, [other](auto& k) { k["disc_hypothesis"] = other; }), "disc_hypothesis:");
  }
  // The claim's constants are the claim's: a changed one breaks the identity (thm5_decay's condition is built
  // from alpha so that its identity holds for every alpha; the printed condition's does not).
  expect_rejected(
      checked_after(t44->file("thm5.decrease"), [](auto& k) { k["constants"]["condition"]["alpha"] = "1/3"; }),
      "remainder");
}

TEST_F(ExactProofFiles, TheDifferenceQuotientsMultipliersAndRemainderAreChecked) {
  const nlohmann::json j = t44->file("lipschitz.linear");
  EXPECT_EQ(j["argument"], "difference-quotient");
  ASSERT_EQ(j["multipliers"].size(), 2u);
  expect_rejected(checked_after(j, [](auto& k) { k["multipliers"].erase(1); }), "remainder:");
  expect_rejected(checked_after(j, [](auto& k) { k["multipliers"][0]["lambda"] = "1"; }), "remainder:");
  expect_rejected(checked_after(j, [](auto& k) { k["multipliers"][0]["lambda"] = "-2"; }), "multiplier 0");
  expect_rejected(checked_after(j, [](auto& k) { k["multipliers"][1]["hypothesis"] = 0; }), "multiplier 1");
  expect_rejected(checked_after(j, [](auto& k) { k["constant"] = "-1"; }), "constant:");
  expect_rejected(checked_after(j, [](auto& k) { k["margin"] = "1/100"; }), "margin:");
  // gamma_h = 1, below h's Lipschitz constant on D: the remainder's constant changes (and is > 0)
  expect_rejected(checked_after(j, [](auto& k) { k["constants"]["condition"]["gamma_h"] = "1"; }), "constant:");
  expect_rejected(checked_after(j,
                                [](auto& k) {
                                  k["constants"]["condition"]["gamma_h"] = "1";
                                  k["constant"] = "255";
                                }),
                  "constant: 255 > 0");
  expect_rejected(checked_after(j, [](auto& k) { k["argument"] = "shrunk-norm"; }), "argument:");
}

TEST_F(ExactProofFiles, TheShrunkNormsCasesAreEachChecked) {
  const nlohmann::json j = t44->file("prop1.everywhere");
  EXPECT_EQ(j["argument"], "shrunk-norm");
  ASSERT_EQ(j["cases"].size(), 2u);  // the two branches of prop1's max
  EXPECT_EQ(j["cases"][0]["bound"], "quadratic");
  EXPECT_EQ(j["cases"][1]["bound"], "reverse-triangle");
  expect_rejected(checked_after(j, [](auto& k) { k["cases"].erase(1); }), "case 1: missing");
  expect_rejected(checked_after(j, [](auto& k) { k["cases"].push_back(k["cases"][0]); }), "cases: 3 recorded");
  expect_rejected(checked_after(j, [](auto& k) { k["cases"][1]["W"] = "1/3"; }), "case 1: r n G is not");
  expect_rejected(checked_after(j, [](auto& k) { k["cases"][1]["W"] = "-1/4"; }), "case 1: W < 0");
  expect_rejected(checked_after(j, [](auto& k) { k["cases"][0]["constant"] = "-1"; }), "case 0: the constant");
  expect_rejected(checked_after(j, [](auto& k) { std::swap(k["cases"][0], k["cases"][1]); }), "case 0:");
  // the error bound doubled: G <= 0 fails on the branch the reverse triangle inequality closed
  expect_rejected(checked_after(j,
                                [](auto& k) {
                                  const mpq_class r(k["constants"]["error_radius"].template get<std::string>());
                                  k["constants"]["error_radius"] = mpq_class(2 * r).get_str();
                                }),
                  "case");
}

TEST(ShareLemmaProofFiles, CarryEachLemmasProofAndAreCheckedThroughThem) {
  // prop1.sampled: the closed form, its lemma the attained-margin proof of prop1.everywhere (2 alpha Ts <= 1);
  // thm6.sampled: the lemma at T = Ts, proved by branch and bound with v eliminated by duality.
  CertifyOptions opt = test_support::quick({"prop1.sampled", "thm6.sampled"}, 1);
  opt.record_proofs = true;
  opt.max_boxes = 100000;
  const Proofs p{certify_parameter_set(bundled("thesis-4.4"), "thesis-4.4.yaml", opt)};
  for (const auto& [id, lemma_method] :
       {std::pair{"prop1.sampled", "attained-margin"}, std::pair{"thm6.sampled", "duality"}}) {
    SCOPED_TRACE(id);
    ASSERT_EQ(p.entry(id).status, ProofStatus::proved) << p.entry(id).note;
    const nlohmann::json j = p.file(id);
    EXPECT_EQ(j["method"], "share-lemmas");
    ASSERT_EQ(j["lemmas"].size(), 1u);  // thesis-4.4's robots have the same constants: one lemma, w = 1/2
    EXPECT_EQ(j["lemmas"][0]["method"], lemma_method);
    // the other robot's constants, those that differ per robot: here the claim's robot's
    EXPECT_EQ(j["other_robot"], (nlohmann::json{{"w", "1/2"}, {"gamma", j["constants"]["condition"]["gamma"]}}));
    const proofcheck::ProofCheck c = proofcheck::check_proof(j, std::string(id) + ".json");
    EXPECT_EQ(c.verdict, proofcheck::ProofVerdict::valid) << c.reason;
    // a file written before the other robot's constants were recorded; a share not the pair's; bad input
    expect_rejected(checked_after(j, [](auto& k) { k.erase("other_robot"); }), "other_robot: missing (a file written");
    expect_rejected(checked_after(j, [](auto& k) { k["other_robot"]["w"] = "1/3"; }),
                    "other_robot: its w 1/3 and the claim's 1/2 do not sum to 1");
    EXPECT_THROW(checked_after(j, [](auto& k) { k["other_robot"] = "robot 2"; }), InputError);
    EXPECT_THROW(checked_after(j, [](auto& k) { k["other_robot"].erase("gamma"); }), InputError);
    expect_rejected(checked_after(j, [](auto& k) { k["lemmas"].erase(0); }), "lemmas: 0 recorded");
    expect_rejected(checked_after(j, [](auto& k) { k["constants"]["Ts"] = "10"; }), "lemma 0: ");
    expect_rejected(checked_after(j, [](auto& k) { k["lemmas"][0]["claim"] = "cor1.everywhere"; }),
                    "lemma 0: cor1.everywhere is not the everywhere claim");
    // the lemma twice: robot 2's, with the same constants (w = 1/2 each), is the pair's
    EXPECT_EQ(checked_after(j, [](auto& k) { k["lemmas"].push_back(k["lemmas"][0]); }).verdict,
              proofcheck::ProofVerdict::valid);
    expect_rejected(checked_after(j,
                                  [](auto& k) {
                                    k["lemmas"].push_back(k["lemmas"][0]);
                                    k["lemmas"].push_back(k["lemmas"][0]);
                                  }),
                    "lemmas: 3 recorded");
  }
  const nlohmann::json thm6 = p.file("thm6.sampled");
  expect_rejected(checked_after(thm6, [](auto& k) { k["lemmas"][0]["boxes"].erase(3); }),
                  "lemma 0 (thm6.everywhere): at box 3:");
  expect_rejected(checked_after(thm6, [](auto& k) { k["lemmas"][0]["constants"]["share_hold_time"] = "0"; }),
                  "lemma 0 (thm6.everywhere): ");
  const nlohmann::json prop1 = p.file("prop1.sampled");
  expect_rejected(checked_after(prop1, [](auto& k) { k["lemmas"][0]["cases"].erase(0); }),
                  "lemma 0 (prop1.everywhere): case");
  // the other robot's gamma recorded as another: the one lemma is the claim's robot's, none the other's
  expect_rejected(checked_after(prop1, [](auto& k) { k["other_robot"]["gamma"] = "1/4"; }),
                  "lemmas: none is the other robot's");
}

TEST(ActivationProofFiles, CarryTheClosedFormsInputsAndAreRederivedExactly) {
  // thesis-4.4: two symmetric tags per robot (lever 0), uniform noise; hexagon-6: six tags (the shortest arms).
  for (const std::string set : {"thesis-4.4", "hexagon-6"}) {
    SCOPED_TRACE(set);
    const Proofs p = certified(set, {"activation.range"});
    const CertificateEntry& e = p.entry("activation.range");
    ASSERT_EQ(e.status, ProofStatus::proved) << e.note;
    const nlohmann::json j = p.file("activation.range");
    EXPECT_EQ(j["checkable"], true);
    EXPECT_EQ(j["method"], "closed-form");
    const proofcheck::ProofCheck c = proofcheck::check_proof(j, "activation.range.json");
    ASSERT_EQ(c.verdict, proofcheck::ProofVerdict::valid) << c.reason;
    ASSERT_TRUE(c.margin && e.margin && e.activation);
    // The certificate's margin is its exact closed form rounded down, but with its ε in doubles: the tags' arms
    // rounded to nearest (hexagon-6), where the file bounds each arm from above. Equal up to rounding.
    EXPECT_LE(mpq_class(*e.margin), mpq_class(*c.margin) + mpq_class(1, 1000000000000));
    EXPECT_NEAR(mpq_class(j["smallest_safe"].get<std::string>()).get_d(), e.activation->smallest_safe, 1e-12);
    // the verdict follows the closed form: r_act just below r* (with the derived numbers updated) is rejected
    expect_rejected(checked_after(j,
                                  [](auto& k) {
                                    const mpq_class r_star(k["smallest_safe"].template get<std::string>());
                                    const mpq_class r_act = r_star - mpq_class(1, 1000);
                                    const mpq_class closest(k["closest_distance"].template get<std::string>());
                                    const mpq_class old(k["inputs"]["activation_range"].template get<std::string>());
                                    k["inputs"]["activation_range"] = r_act.get_str();
                                    k["closest_distance"] = mpq_class(closest - old + r_act).get_str();
                                  }),
                    "closed form: r_act = ");
    expect_rejected(checked_after(j, [](auto& k) { k["inputs"]["activation_range"] = "3"; }), "closest_distance:");
    expect_rejected(checked_after(j, [](auto& k) { k["range_error"]["noise"] = "1"; }), "range_error: the recorded");
    expect_rejected(checked_after(j, [](auto& k) { k["range_error"]["lever"]["value"] = "1/7"; }),
                    "lever: the recorded lever");
    expect_rejected(checked_after(j, [](auto& k) { k["speed"]["s"] = "1/10"; }), "speed: s = 1/10 is below kb");
    expect_rejected(checked_after(j, [](auto& k) { k["speed"]["corners"].erase(3); }), "speed: corner 3: missing");
    expect_rejected(checked_after(j, [](auto& k) { k["speed"]["corners"][1]["norm2"] = "1/3"; }),
                    "speed: corner 1: the recorded");
    expect_rejected(checked_after(j, [](auto& k) { k["inputs"]["v_box"][0][1] = "2"; }),
                    "speed: corner 2: not the box");
    expect_rejected(checked_after(j, [](auto& k) { k["smallest_safe"] = "2"; }), "smallest_safe:");
    expect_rejected(checked_after(j, [](auto& k) { k["margin"] = "1"; }), "margin:");
    // s >= kb also bounds every admissible speed (Assumption 1), whatever the corners
    EXPECT_EQ(checked_after(j,
                            [](auto& k) {
                              k["inputs"]["kb"] = "1/10";
                              k["speed"]["s"] = "1/10";
                              const mpq_class s(k["speed"]["s"].template get<std::string>());
                              const mpq_class R(k["inputs"]["R"].template get<std::string>());
                              const mpq_class Ts(k["inputs"]["Ts"].template get<std::string>());
                              const mpq_class eps(k["range_error"]["total"].template get<std::string>());
                              const mpq_class r_act(k["inputs"]["activation_range"].template get<std::string>());
                              const mpq_class closest = r_act - eps - 2 * s * Ts;
                              k["closest_distance"] = closest.get_str();
                              k["smallest_safe"] = mpq_class(2 * R + eps + 2 * s * Ts).get_str();
                              k["margin"] = mpq_class(closest * closest - 4 * R * R).get_str();
                            })
                  .verdict,
              proofcheck::ProofVerdict::valid);
    EXPECT_THROW(proofcheck::check_proof(
                     [&] {
                       nlohmann::json k = j;
                       k.erase("speed");
                       return k;
                     }(),
                     "x.json"),
                 InputError);
    if (set == "thesis-4.4") {
      EXPECT_EQ(j["range_error"]["lever"]["argument"], "symmetric-pairs");
      expect_rejected(checked_after(j, [](auto& k) { k["inputs"]["tags1"][0][0] = "1/3"; }),
                      "lever: a robot's two tags are not symmetric");
      expect_rejected(checked_after(j, [](auto& k) { k["inputs"]["tags2"].erase(1); }), "lever: symmetric pairs need");
      expect_rejected(checked_after(j,
                                    [](auto& k) {
                                      for (const char* t : {"tags1", "tags2"}) {
                                        k["inputs"][t][0][0] = "2/5";
                                        k["inputs"][t][1][0] = "-2/5";
                                      }
                                    }),
                      "lever: the tag arm exceeds 2R/3");
    } else {
      ASSERT_EQ(j["range_error"]["lever"]["argument"], "shortest-arms");
      expect_rejected(checked_after(j, [](auto& k) { k["range_error"]["lever"]["arms"].erase(1); }),
                      "lever: arm 1: missing");
      expect_rejected(checked_after(j, [](auto& k) { k["range_error"]["lever"]["arms"][1]["bound"] = "3/20"; }),
                      "lever: arm 1: the bound 3/20 is below");
      expect_rejected(checked_after(j, [](auto& k) { k["range_error"]["lever"]["arms"][0]["tag"] = 6; }),
                      "lever: arm 0: robot 1 has no tag 6");
    }
  }
}

/// A proof directory in memory: file name → bytes, counting each file's reads.
struct MemoryDirectory {
  std::map<std::string, std::string> files;
  std::map<std::string, int> reads;
  proofcheck::ProofDirectory directory() {
    return proofcheck::ProofDirectory(
        [this](const std::string& name) -> std::optional<std::string> {
          ++reads[name];
          const auto f = files.find(name);
          if (f == files.end()) return std::nullopt;
          return f->second;
        },
        "mem/");
  }
};

/// Edits of one proof file, each checked as a new file of `dir` (so the siblings' verdicts are reused).
struct EditedProofs {
  MemoryDirectory& mem;
  proofcheck::ProofDirectory& dir;
  const nlohmann::json& proof;
  int edits = 0;
  proofcheck::ProofCheck check(const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json k = proof;
    edit(k);
    const std::string name = fmt::format("edited{}.json", ++edits);
    mem.files[name] = k.dump(1) + "\n";
    return dir.file(name).check;
  }
};

TEST(ShareLemmaProofFiles, ASampledEntryClosedByTheEverywhereProofNamesItsSiblingFile) {
  // thesis-4.4's prop2.sampled: the share lemmas are not proved at T = 1/(2 alpha) by their own branch and bound;
  // the certificate closes it by prop2.everywhere, whose proof file is the lemma (not a copy).
  const Proofs p = certified("thesis-4.4", {"prop2.everywhere", "prop2.sampled"});
  ASSERT_EQ(p.entry("prop2.sampled").status, ProofStatus::proved) << p.entry("prop2.sampled").note;
  MemoryDirectory mem;
  write_proof_files(p.cert, [&](const std::string& name, const std::string& bytes) { mem.files[name] = bytes; });
  ASSERT_EQ(mem.files.size(), 2u);
  const nlohmann::json j = nlohmann::json::parse(mem.files.at("prop2.sampled.json"));
  ASSERT_EQ(j["method"], "share-lemmas");
  ASSERT_EQ(j["lemmas"].size(), 1u);
  EXPECT_EQ(j["lemmas"][0]["file"], "prop2.everywhere.json");
  EXPECT_EQ(j["lemmas"][0]["bytes"], mem.files.at("prop2.everywhere.json").size());
  EXPECT_EQ(j["lemmas"][0]["fnv1a64"], file_digest(mem.files.at("prop2.everywhere.json")).fnv1a64);
  EXPECT_FALSE(j["lemmas"][0].contains("boxes"));              // named, not embedded
  EXPECT_EQ(proof_json(p.cert, p.entry("prop2.sampled")), j);  // the digest without the written bytes: the same
  {
    // valid; the sibling read and checked once, however many files name it and though it is checked on its own too
    mem.files["x.sampled.json"] = mem.files.at("prop2.sampled.json");
    proofcheck::ProofDirectory dir = mem.directory();
    const proofcheck::ProofCheck c = dir.file("prop2.sampled.json").check;
    EXPECT_EQ(c.verdict, proofcheck::ProofVerdict::valid) << c.reason;
    EXPECT_EQ(c.boxes, dir.file("prop2.everywhere.json").check.boxes);  // the lemma's boxes, counted
    EXPECT_EQ(dir.file("x.sampled.json").check.verdict, proofcheck::ProofVerdict::valid);
    EXPECT_EQ(dir.file("prop2.everywhere.json").check.verdict, proofcheck::ProofVerdict::valid);
    EXPECT_EQ(mem.reads["prop2.everywhere.json"], 1);
    mem.files.erase("x.sampled.json");
  }
  const auto checked_in = [&](std::map<std::string, std::string> files, const nlohmann::json& sampled) {
    MemoryDirectory m{std::move(files), {}};
    m.files["prop2.sampled.json"] = sampled.dump(1) + "\n";
    return m.directory().file("prop2.sampled.json").check;
  };
  const std::string piece = "lemma 0 (prop2.everywhere.json): ";
  // the sibling missing
  expect_rejected(checked_in({}, j), piece + "missing from the proof directory");
  // the sibling altered (one byte): its digest no longer matches
  std::map<std::string, std::string> altered = mem.files;
  altered["prop2.everywhere.json"].back() = ' ';
  expect_rejected(checked_in(altered, j), piece + "the file has");
  // the recorded digest or size altered
  expect_rejected(checked_in(mem.files,
                             [&] {
                               nlohmann::json k = j;
                               k["lemmas"][0]["fnv1a64"] = "0123456789abcdef";
                               return k;
                             }()),
                  piece + "the file has");
  expect_rejected(checked_in(mem.files,
                             [&] {
                               nlohmann::json k = j;
                               k["lemmas"][0]["bytes"] = 17;
                               return k;
                             }()),
                  piece + "the file has");
  // the sibling itself rejected (a box removed), with the digest of the altered file: rejected, naming it and the box
  std::map<std::string, std::string> tampered = mem.files;
  nlohmann::json everywhere = nlohmann::json::parse(tampered.at("prop2.everywhere.json"));
  everywhere["boxes"].erase(3);
  tampered["prop2.everywhere.json"] = everywhere.dump(1) + "\n";
  nlohmann::json redigested = j;
  redigested["lemmas"][0]["bytes"] = tampered["prop2.everywhere.json"].size();
  redigested["lemmas"][0]["fnv1a64"] = file_digest(tampered["prop2.everywhere.json"]).fnv1a64;
  expect_rejected(checked_in(tampered, redigested), piece + "at box 3: ");
  // the lemma removed; the share-lemma conditions linking the two files
  expect_rejected(checked_in(mem.files,
                             [&] {
                               nlohmann::json k = j;
                               k["lemmas"].erase(0);
                               return k;
                             }()),
                  "lemmas: 0 recorded");
  expect_rejected(checked_in(mem.files,
                             [&] {
                               nlohmann::json k = j;
                               k["constants"]["Ts"] = "10";
                               return k;
                             }()),
                  piece + "the everywhere form covers the hold time Ts only when 2 alpha Ts <= 1");
  expect_rejected(checked_in(mem.files,
                             [&] {
                               nlohmann::json k = j;
                               k["constants"]["error_radius"] = "1";
                               return k;
                             }()),
                  piece + "its error radius");
  expect_rejected(checked_in(mem.files,
                             [&] {
                               nlohmann::json k = j;
                               k["constants"]["condition"]["R"] = "1";
                               return k;
                             }()),
                  piece + "its R or kb is not the claim's");
  // a name that is not a sibling's; no directory at all
  expect_rejected(checked_in(mem.files,
                             [&] {
                               nlohmann::json k = j;
                               k["lemmas"][0]["file"] = "../prop2.everywhere.json";
                               return k;
                             }()),
                  "lemma 0 (../prop2.everywhere.json): not a proof file's name");
  expect_rejected(proofcheck::check_proof(j, "prop2.sampled.json"), piece + "a sibling file, and no proof directory");
}

/// thesis-4.4's prop2 with unequal per-pair shares: the certificate's entries, the share lemmas' own passes
/// small (they do not prove prop2's lemmas at 1/(2 alpha) within these budgets).
Certificate prop2_with_shares(const ParameterSet& ps, std::vector<std::string> claims, std::vector<double> shares,
                              long max_boxes) {
  CertifyOptions opt = test_support::quick(std::move(claims), 1);
  opt.record_proofs = true;
  opt.max_boxes = max_boxes;
  opt.falsifier_budget = 100;
  opt.shares = std::move(shares);
  return certify_parameter_set(ps, ps.name + ".yaml", opt);
}

const CertificateEntry& entry_at(const Certificate& c, const std::string& id, int robot, double share) {
  for (const CertificateEntry& e : c.entries)
    if (e.id == id && e.robot == robot && e.share == share) return e;
  throw std::runtime_error(fmt::format("no entry {} (robot {}, w = {})", id, robot, share));
}

std::vector<std::string> lemma_files_of(const CertificateEntry& e) {
  return e.proof ? e.proof->lemma_files : std::vector<std::string>{};
}

TEST(ShareLemmaProofFiles, UnequalSharesPairTheRobotsLemmaAtWWithTheOthersAtOneMinusW) {
  // --shares 0.25,0.75 on thesis-4.4 (robots alike but for the share): the sampled entry at w needs robot 1's
  // prop2.everywhere at w and robot 2's at 1 - w, which is robot 1's entry at share 1 - w. The share lemmas'
  // own passes leave both entries unknown; the certificate's everywhere entries close them, and the proof files
  // name the two siblings and check.
  const ParameterSet ps = bundled("thesis-4.4");
  const Certificate alone = prop2_with_shares(ps, {"prop2.sampled"}, {0.25, 0.75}, 6000);
  for (double w : {0.25, 0.75}) EXPECT_EQ(entry_at(alone, "prop2.sampled", 1, w).status, ProofStatus::unknown);

  const Certificate c = prop2_with_shares(ps, {"prop2.everywhere", "prop2.sampled"}, {0.25, 0.75}, 6000);
  ASSERT_EQ(c.entries.size(), 4u);  // robots alike: robot 1 per share only
  for (double w : {0.25, 0.75}) {
    SCOPED_TRACE(w);
    ASSERT_EQ(entry_at(c, "prop2.everywhere", 1, w).status, ProofStatus::proved);
    const CertificateEntry& e = entry_at(c, "prop2.sampled", 1, w);
    ASSERT_EQ(e.status, ProofStatus::proved) << e.note;
    EXPECT_EQ(e.stopped_by, "complete");
    EXPECT_TRUE(e.hold_time->closed_form_confirmed);
    EXPECT_NE(e.method.find(fmt::format("`prop2.everywhere` (w = {}) and `prop2.everywhere` (w = {})", w, 1 - w)),
              std::string::npos)
        << e.method;
    EXPECT_EQ(lemma_files_of(e), (std::vector<std::string>{fmt::format("prop2.everywhere.w{}.json", w),
                                                           fmt::format("prop2.everywhere.w{}.json", 1 - w)}));
  }
  MemoryDirectory mem;
  write_proof_files(c, [&](const std::string& name, const std::string& bytes) { mem.files[name] = bytes; });
  ASSERT_EQ(mem.files.size(), 4u);
  proofcheck::ProofDirectory dir = mem.directory();  // each file checked once, the edited files below too
  for (const auto& [name, bytes] : mem.files) {
    const proofcheck::ProofCheck check = dir.file(name).check;
    EXPECT_EQ(check.verdict, proofcheck::ProofVerdict::valid) << name << ": " << check.reason;
  }
  // A mismatched pairing is rejected: the lemma at w twice (the other robot's named at w, not 1 - w), or the
  // robot's own lemma alone.
  const nlohmann::json j = nlohmann::json::parse(mem.files.at("prop2.sampled.w0.25.json"));
  EditedProofs edited{mem, dir, j};
  expect_rejected(edited.check([](nlohmann::json& k) { k["lemmas"][1] = k["lemmas"][0]; }),
                  "lemmas: the shares sum to 1/2, not the pair's");
  expect_rejected(edited.check([](nlohmann::json& k) { k["lemmas"].erase(1); }),
                  "lemmas: the shares sum to 1/4, not the pair's");
  // lemmas whose shares sum to 1 but neither of which is the claim's robot's own (its gamma another), or with a
  // constant the pair shares not the claim's
  expect_rejected(edited.check([](nlohmann::json& k) { k["constants"]["condition"]["gamma"] = "1/4"; }),
                  "lemma 0 (prop2.everywhere.w0.25.json): its w = 1/4 and gamma = " + mpq_class(0.3).get_str() +
                      " are neither the claim's robot's (w = 1/4, gamma = 1/4) nor the other robot's (other_robot: "
                      "w = 3/4, gamma = " +
                      mpq_class(0.3).get_str() + ")");
  // the recorded other robot's share: the claim's and it must sum to 1
  expect_rejected(edited.check([](nlohmann::json& k) { k["other_robot"]["w"] = "1/4"; }),
                  "other_robot: its w 1/4 and the claim's 1/4 do not sum to 1");
  expect_rejected(
      edited.check([](nlohmann::json& k) { k["constants"]["condition"]["alpha"] = "1/3"; }),
      "lemma 0 (prop2.everywhere.w0.25.json): its alpha, eta, M, Mdot, gamma_h, m1 or m2 is not the claim's");
  expect_rejected(
      edited.check([](nlohmann::json& k) { k["constants"]["condition"]["m2"] = "1/40"; }),
      "lemma 0 (prop2.everywhere.w0.25.json): its alpha, eta, M, Mdot, gamma_h, m1 or m2 is not the claim's");
}

TEST(ShareLemmaProofFiles, ASampledEntryStaysUnknownWhenALemmaItNeedsIsNotProvedHere) {
  const ParameterSet ps = bundled("thesis-4.4");
  // 3000 boxes: prop2.everywhere is proved at w = 0.75, not at w = 0.25; the entry at 0.75 has its own lemma but not
  // the other robot's (at 0.25), the entry at 0.25 neither of the two.
  const Certificate small = prop2_with_shares(ps, {"prop2.everywhere", "prop2.sampled"}, {0.25, 0.75}, 3000);
  ASSERT_EQ(entry_at(small, "prop2.everywhere", 1, 0.75).status, ProofStatus::proved);
  ASSERT_EQ(entry_at(small, "prop2.everywhere", 1, 0.25).status, ProofStatus::unknown);
  for (double w : {0.25, 0.75}) {
    const CertificateEntry& e = entry_at(small, "prop2.sampled", 1, w);
    EXPECT_EQ(e.status, ProofStatus::unknown) << w << ": " << e.method;
    EXPECT_EQ(e.proof, nullptr);
  }
  // --shares 0.25 alone: the other robot's lemma at 0.75 is not a claim of this certificate.
  const Certificate one = prop2_with_shares(ps, {"prop2.everywhere", "prop2.sampled"}, {0.25}, 6000);
  ASSERT_EQ(entry_at(one, "prop2.everywhere", 1, 0.25).status, ProofStatus::proved);
  EXPECT_EQ(entry_at(one, "prop2.sampled", 1, 0.25).status, ProofStatus::unknown);
  // --shares 0.5: the robots alike, the one lemma at w = 1/2 serves both.
  const Certificate half = prop2_with_shares(ps, {"prop2.everywhere", "prop2.sampled"}, {0.5}, 6000);
  EXPECT_EQ(entry_at(half, "prop2.sampled", 1, 0.5).status, ProofStatus::proved);
  EXPECT_EQ(lemma_files_of(entry_at(half, "prop2.sampled", 1, 0.5)),
            std::vector<std::string>{"prop2.everywhere.w0.5.json"});
}

TEST(ShareLemmaProofFiles, WithUnequalErrorBoundsEachRobotsLemmaIsItsOwnEntryAtItsShare) {
  // gamma = (0.3, 0.25): every share-dependent claim is decided per robot and share. The sampled entry of robot r
  // at w names robot r's everywhere file at w and the other robot's at 1 - w (it named the other robot's at w,
  // a pairing the checker rejects: the shares summed to 2w).
  ParameterSet ps = bundled("thesis-4.4");
  ps.gamma = {0.3, 0.25};
  const auto file = [](int robot, double w) {
    return fmt::format("prop2.everywhere{}.w{}.json", robot == 2 ? ".r2" : "", w);
  };
  // the view's robots in order: robot 1 holds w when it is the entry's robot, else 1 - w
  const auto lemmas = [&](int robot, double w) {
    const double w1 = robot == 1 ? w : 1 - w;
    return std::vector<std::string>{file(1, w1), file(2, 1 - w1)};
  };
  const Certificate c = prop2_with_shares(ps, {"prop2.everywhere", "prop2.sampled"}, {0.4, 0.6}, 3000);
  ASSERT_EQ(c.entries.size(), 8u);
  for (int robot : {1, 2})
    for (double w : {0.4, 0.6}) {
      SCOPED_TRACE(fmt::format("robot {}, w = {}", robot, w));
      const CertificateEntry& e = entry_at(c, "prop2.sampled", robot, w);
      ASSERT_EQ(e.status, ProofStatus::proved) << e.note;
      EXPECT_EQ(lemma_files_of(e), lemmas(robot, w));
    }
  MemoryDirectory mem;
  write_proof_files(c, [&](const std::string& name, const std::string& bytes) { mem.files[name] = bytes; });
  ASSERT_EQ(mem.files.size(), 8u);
  proofcheck::ProofDirectory dir = mem.directory();
  for (const auto& [name, bytes] : mem.files) {
    const proofcheck::ProofCheck check = dir.file(name).check;
    EXPECT_EQ(check.verdict, proofcheck::ProofVerdict::valid) << name << ": " << check.reason;
  }
  // Each sampled file records the other robot's w and gamma in its view, which its lemma must carry.
  const auto q = [](double x) { return mpq_class(x).get_str(); };
  const auto sampled = [&](int robot, double w) {
    return nlohmann::json::parse(mem.files.at(fmt::format("prop2.sampled{}.w{}.json", robot == 2 ? ".r2" : "", w)));
  };
  for (int robot : {1, 2})
    for (double w : {0.4, 0.6})
      EXPECT_EQ(sampled(robot, w)["other_robot"],
                (nlohmann::json{{"w", q(1 - w)}, {"gamma", q(ps.gamma[static_cast<std::size_t>(2 - robot)])}}))
          << robot << " " << w;
  // Robot 1's entry at 0.4, hand-edited: the other lemma robot 1's own at 1 - w (gamma 0.3, not robot 2's 0.25),
  // the recorded other robot's gamma changed, the field removed (a file written before it was recorded).
  const nlohmann::json j = sampled(1, 0.4);
  ASSERT_EQ(j["lemmas"][1]["file"], file(2, 0.6));
  EditedProofs edited{mem, dir, j};
  const std::string own_lemma = file(1, 0.6);
  expect_rejected(edited.check([&](nlohmann::json& k) {
    k["lemmas"][1] = {{"file", own_lemma},
                      {"bytes", mem.files.at(own_lemma).size()},
                      {"fnv1a64", file_digest(mem.files.at(own_lemma)).fnv1a64}};
  }),
                  "lemma 1 (" + own_lemma + "): its w = " + q(0.6) + " and gamma = " + q(0.3) +
                      " are neither the claim's robot's (w = " + q(0.4) + ", gamma = " + q(0.3) +
                      ") nor the other robot's (other_robot: w = " + q(0.6) + ", gamma = " + q(0.25) + ")");
  expect_rejected(edited.check([&](nlohmann::json& k) { k["other_robot"]["gamma"] = q(0.3); }),
                  "lemma 1 (" + file(2, 0.6) + "): its w = " + q(0.6) + " and gamma = " + q(0.25) + " are neither");
  expect_rejected(edited.check([](nlohmann::json& k) { k.erase("other_robot"); }),
                  "other_robot: missing (a file written before the other robot's w and gamma were recorded)");
  // 2000 boxes: robot 2's prop2.everywhere at w = 0.4 is not proved. The two entries that need it — robot 1's at
  // 0.6 and robot 2's at 0.4 — stay unknown; the two that need robot 2's at 0.6 are closed.
  const Certificate small = prop2_with_shares(ps, {"prop2.everywhere", "prop2.sampled"}, {0.4, 0.6}, 2000);
  ASSERT_EQ(entry_at(small, "prop2.everywhere", 2, 0.4).status, ProofStatus::unknown);
  for (const auto& [robot, w] : {std::pair{1, 0.6}, std::pair{2, 0.4}})
    EXPECT_EQ(entry_at(small, "prop2.sampled", robot, w).status, ProofStatus::unknown) << robot << " " << w;
  for (const auto& [robot, w] : {std::pair{1, 0.4}, std::pair{2, 0.6}}) {
    const CertificateEntry& e = entry_at(small, "prop2.sampled", robot, w);
    EXPECT_EQ(e.status, ProofStatus::proved) << robot << " " << w << ": " << e.note;
    EXPECT_EQ(lemma_files_of(e), lemmas(robot, w));
  }
}

TEST(MarkovMargin, BracketsTheThresholdAndBoundsTheWorstCaseFromBelow) {
  const ParameterSet ps = bundled("example1");
  const verify::Claim claim = verify::make_claim(verify::ClaimId::thm6_markov, ps);
  const auto m = markov_margin(claim.constants.condition);
  ASSERT_TRUE(m.has_value());
  const ConditionParams<double>& c = claim.constants.condition;
  EXPECT_LE(thm6_gamma1(m->r_lo, c), 2.0 / c.eta * thm6_expected_gamma1(c.m1, c.m2, c) * (1 + 1e-12));
  EXPECT_NEAR(m->r_lo, 0.457, 1e-3);  // docs/claims.md: Example 1's r* = 0.457, worst case 0.0382
  EXPECT_NEAR(0.5 * c.eta - m->margin, 0.0382, 1e-4);
  EXPECT_LE(m->margin, 0.5 * c.eta - verify::worst_case_tail(c.m1, c.m2, m->r_lo).sup + 1e-15);
  ConditionParams<double> none = c;
  none.m1 = none.m2 = 0.0;  // E Gamma1 = 0: Markov's step has no z* > 0
  EXPECT_FALSE(markov_margin(none).has_value());
  ConditionParams<double> impossible = c;
  impossible.m2 = 0.5 * c.m1 * c.m1;  // m1^2 > m2: no law has these moments
  EXPECT_FALSE(markov_margin(impossible).has_value());
}

}  // namespace
}  // namespace relsafe::certify
