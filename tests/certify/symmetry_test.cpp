// The symmetry reduction of the everywhere claims (claim_symmetry.hpp, docs/certify.md "Symmetry"):
//  - every claim on kOrthogonallyInvariantClaims takes exactly the same values (each hypothesis's sides and
//    the conclusion's) at (Qp̂, Qe, Qv) as at (p̂, e, v), for every Q of the square's 8 symmetries and rational
//    rotations and reflections, at random
//    rational points, random parameter sets and every variant of the claim, in exact arithmetic — the test
//    that catches a wrong entry of the list (a control shows that it catches a function that is not invariant);
//  - the prover reduces only listed claims whose U_ad is symmetric about both axes;
//  - a reduced proof goes end to end (certificate, proof file, checker), and the checker rejects every
//    reduction it cannot verify, saying why.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <array>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "certify_test_support.hpp"
#include "exact_scalars.hpp"
#include "relsafe/certify/claim_symmetry.hpp"
#include "relsafe/certify/proof_export.hpp"
#include "relsafe/certify/reduced_claims.hpp"
#include "relsafe/proofcheck/proof_check.hpp"
#include "relsafe/testing/bundled.hpp"
#include "relsafe/verify/testing/generators.hpp"

namespace relsafe::certify {
namespace {

using verify::Algebraic;
using verify::ClaimId;

/// An orthogonal map with rational entries, Q = [[a, b], [c, d]] / den: the square's 8 symmetries (den = 1) and
/// rotations and reflections by Pythagorean angles (exact in rationals), which the ray's reduction relies on.
struct OrthogonalMap {
  int a, b, c, d, den;
  template <class T>
  void apply(const T* in, T* out) const {
    out[0] = (T(a) * in[0] + T(b) * in[1]) / T(den);
    out[1] = (T(c) * in[0] + T(d) * in[1]) / T(den);
  }
};

std::vector<OrthogonalMap> square_group() {
  std::vector<OrthogonalMap> g;
  for (int sx : {1, -1})
    for (int sy : {1, -1}) {
      g.push_back({sx, 0, 0, sy, 1});  // diag(±1, ±1)
      g.push_back({0, sx, sy, 0, 1});  // ... after the swap x <-> y
    }
  return g;
}
std::vector<OrthogonalMap> some_orthogonal_maps() {
  std::vector<OrthogonalMap> g = square_group();
  for (const auto& [x, y, r] : {std::array{3, 4, 5}, std::array{5, 12, 13}, std::array{8, 15, 17}}) {
    g.push_back({x, -y, y, x, r});  // rotations
    g.push_back({y, x, -x, y, r});
    g.push_back({x, y, y, -x, r});  // reflections
  }
  return g;
}

/// Q applied to each of the pairs (p̂, e, v) of the coordinates [p̂, e, v] (or [p̂, e] when n = 4).
template <class T>
std::array<T, 6> transformed(const OrthogonalMap& q, const std::array<T, 6>& x, int n) {
  std::array<T, 6> y = x;
  for (int k = 0; k + 1 < n; k += 2) q.apply(&x[static_cast<std::size_t>(k)], &y[static_cast<std::size_t>(k)]);
  return y;
}

/// Whether the two evaluations agree exactly, side by side; `what` says where they do not.
template <class T>
bool same_values(const verify::ClaimValues<T>& a, const verify::ClaimValues<T>& b, std::string& what) {
  if (a.num_hypotheses != b.num_hypotheses) {
    what = "number of hypotheses";
    return false;
  }
  for (int h = 0; h < a.num_hypotheses; ++h) {
    const auto s = static_cast<std::size_t>(h);
    if (!(a.hypotheses[s].lhs == b.hypotheses[s].lhs) || !(a.hypotheses[s].rhs == b.hypotheses[s].rhs)) {
      what = a.hypotheses[s].name;
      return false;
    }
  }
  if (!(a.conclusion.lhs == b.conclusion.lhs) || !(a.conclusion.rhs == b.conclusion.rhs)) {
    what = a.conclusion.name;
    return false;
  }
  return true;
}

/// A rational coordinate in [−bound, bound] with a small denominator (exact in Algebraic).
Algebraic rational_in(double bound) {
  const int den = *rc::gen::inRange(1, 97);
  const int num = *rc::gen::inRange(-4 * den, 4 * den + 1);
  return Algebraic(num) / Algebraic(den) * Algebraic(bound / 4.0);
}

RC_GTEST_PROP(Symmetry, ListedClaimsTakeTheSameValuesAtEveryImageUnderOrthogonalMaps, ()) {
  const ParameterSet ps =
      *rc::gen::oneOf(rc::gen::just(testing::bundled("hexagon-6")), rc::gen::just(testing::bundled("thesis-remark3")),
                      rc::gen::just(testing::bundled("example1")), verify::testing::parameter_set());
  const ClaimId id = *rc::gen::elementOf(kOrthogonallyInvariantClaims);
  verify::ClaimOptions options;
  options.truth_in_safe_set = *rc::gen::arbitrary<bool>();
  verify::Claim claim = verify::make_claim(id, ps, *rc::gen::inRange(1, 3), options);
  if (*rc::gen::arbitrary<bool>()) claim.constants.share_hold_time = 0.25 * *rc::gen::inRange(1, 9);  // share lemma
  const auto k = claim.constants.cast<Algebraic>();
  std::array<Algebraic, 6> x;
  for (std::size_t i = 0; i < 6; ++i) x[i] = rational_in(i < 2 ? ps.rho_max : (i < 4 ? 1.0 : ps.kb));
  const verify::ClaimValues<Algebraic> at_x = verify::evaluate_claim(id, k, claim.options, x.data());
  for (const OrthogonalMap& q : some_orthogonal_maps()) {
    const std::array<Algebraic, 6> y = transformed(q, x, 6);
    std::string what;
    RC_ASSERT(same_values(at_x, verify::evaluate_claim(id, k, claim.options, y.data()), what));
  }
}

TEST(Symmetry, TheInvarianceCheckCatchesAFunctionThatIsNotInvariant) {
  // The dual claim bounds v over the box by its support function: with a box that is not symmetric about
  // the y axis, the reflection x -> -x changes the conclusion's left side. The check above must see it.
  const verify::Claim claim = verify::make_claim(ClaimId::prop2_everywhere, testing::bundled("hexagon-6"));
  const VelocityBox lopsided{Vec2(-0.5, -0.5), Vec2(0.25, 0.5)};
  const auto k = claim.constants.cast<Algebraic>();
  const std::array<Algebraic, 6> x{Algebraic(1), Algebraic(0.5), Algebraic(0.125),
                                   Algebraic(0), Algebraic(0),   Algebraic(0)};
  const auto at_x = dual_claim(claim.id, claim.options, k, lopsided, 0.0, x.data());
  const std::array<Algebraic, 6> y = transformed(OrthogonalMap{-1, 0, 0, 1, 1}, x, 4);
  std::string what;
  EXPECT_FALSE(same_values(at_x, dual_claim(claim.id, claim.options, k, lopsided, 0.0, y.data()), what));
  // With the symmetric box the same point passes.
  const VelocityBox square{Vec2(-0.5, -0.5), Vec2(0.5, 0.5)};
  EXPECT_TRUE(same_values(dual_claim(claim.id, claim.options, k, square, 0.0, x.data()),
                          dual_claim(claim.id, claim.options, k, square, 0.0, y.data()), what))
      << what;
}

TEST(Symmetry, OnlyListedClaimsWithASymmetricBoxAreReduced) {
  EXPECT_EQ(claim_symmetry(ClaimId::prop2_everywhere, -0.5, 0.5, -0.5, 0.5), ClaimSymmetry::square);
  EXPECT_EQ(claim_symmetry(ClaimId::thm5_decay_everywhere, -1.0, 1.0, -0.25, 0.25), ClaimSymmetry::axes);
  EXPECT_EQ(claim_symmetry(ClaimId::prop2_everywhere, -0.5, 0.25, -0.5, 0.5), ClaimSymmetry::none);
  EXPECT_EQ(claim_symmetry(ClaimId::prop2_everywhere, -0.5, 0.5, -0.5, 0.5000000000000001), ClaimSymmetry::none);
  EXPECT_EQ(claim_symmetry(ClaimId::prop2_everywhere, -0.5, 0.5, -0.5000000000000001, 0.5000000000000001),
            ClaimSymmetry::axes);
  for (ClaimId id : {ClaimId::prop2_boundary, ClaimId::thm5_inclusion, ClaimId::lipschitz_linear,
                     ClaimId::thm5_decrease, ClaimId::prop2_sampled})
    EXPECT_EQ(claim_symmetry(id, -0.5, 0.5, -0.5, 0.5), ClaimSymmetry::none) << verify::claim_name(id);
  for (ClaimId id : kOrthogonallyInvariantClaims)
    EXPECT_EQ(verify::claim_form(id), verify::ClaimForm::everywhere) << verify::claim_name(id);
}

/// A small reduced proof: thm6.everywhere on the §4.4 set (a margin of about 0.15) over a 2 m domain.
struct SmallProof {
  Certificate cert;
  const CertificateEntry* entry = nullptr;
};
SmallProof small_proof(const VelocityBox& v, bool ball_relaxation = false) {
  ParameterSet ps = testing::bundled("thesis-4.4");
  ps.rho_max = 2.0;
  ps.limits.v = v;
  CertifyOptions opt = test_support::quick({"thm6.everywhere"}, 1);
  opt.record_proofs = true;
  opt.ball_relaxation = ball_relaxation;
  SmallProof out{certify_parameter_set(ps, "small.yaml", opt)};
  for (const auto& e : out.cert.entries)
    if (e.id == "thm6.everywhere") out.entry = &e;
  return out;
}

/// The checker's verdict on the file after `edit`.
proofcheck::ProofCheck recheck_after(nlohmann::json j, const std::function<void(nlohmann::json&)>& edit) {
  edit(j);
  return proofcheck::check_proof(j, "edited.json");
}
void expect_refused(const proofcheck::ProofCheck& c, const std::string& because) {
  EXPECT_EQ(c.verdict, proofcheck::ProofVerdict::rejected);
  EXPECT_NE(c.reason.find(because), std::string::npos) << c.reason;
}

class ReducedProof : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    wedge = new SmallProof(small_proof({Vec2(-0.5, -0.5), Vec2(0.5, 0.5)}));
    quadrant = new SmallProof(small_proof({Vec2(-0.5, -0.25), Vec2(0.5, 0.25)}));
    ray = new SmallProof(small_proof({Vec2(-0.5, -0.5), Vec2(0.5, 0.5)}, true));
  }
  static void TearDownTestSuite() {
    delete wedge;
    delete quadrant;
    delete ray;
  }
  static nlohmann::json file(const SmallProof* p) { return proof_json(p->cert, *p->entry); }
  static inline SmallProof* wedge = nullptr;     ///< U_ad a square: the wedge
  static inline SmallProof* quadrant = nullptr;  ///< U_ad a symmetric rectangle: the quadrant
  static inline SmallProof* ray = nullptr;       ///< v relaxed to the k_b ball: the ray (the default)
};

TEST_F(ReducedProof, IsRecordedOverTheWedgeOrTheQuadrantAndValid) {
  for (const auto& [p, group, region] :
       {std::tuple{wedge, "square", "wedge"}, std::tuple{quadrant, "axes", "quadrant"}}) {
    SCOPED_TRACE(group);
    ASSERT_NE(p->entry, nullptr);
    ASSERT_EQ(p->entry->status, ProofStatus::proved) << p->entry->note;
    EXPECT_NE(p->entry->method.find(std::string("over the ") + region), std::string::npos) << p->entry->method;
    EXPECT_NE(to_markdown(p->cert, "").find(std::string("over the ") + region), std::string::npos);
    const nlohmann::json j = file(p);
    EXPECT_EQ(j["symmetry"], group);
    EXPECT_EQ(j["domain"][0][0], "0/1");
    EXPECT_EQ(j["domain"][1][0], "0/1");
    EXPECT_EQ(j["domain"][0][1], "2/1");
    EXPECT_EQ(j["domain"][1][1], "2/1");
    EXPECT_EQ(j["domain"][2][0], "-" + j["domain"][2][1].get<std::string>());
    EXPECT_EQ(j["domain"][3][0], "-" + j["domain"][3][1].get<std::string>());
    const proofcheck::ProofCheck c = proofcheck::check_proof(j, "thm6.everywhere.json");
    EXPECT_EQ(c.verdict, proofcheck::ProofVerdict::valid) << c.reason;
    EXPECT_EQ(c.symmetry_group, group);
    EXPECT_NE(c.symmetry.find(region), std::string::npos) << c.symmetry;
    EXPECT_GT(c.boxes, 0);
  }
  // The wedge's boxes above the diagonal are discharged by its hypothesis.
  const nlohmann::json w = file(wedge);
  bool by_wedge = false;
  for (const auto& b : w["boxes"])
    by_wedge = by_wedge || b.value("hypothesis_name", "").find("the wedge") != std::string::npos;
  EXPECT_TRUE(by_wedge);
}

TEST_F(ReducedProof, TheRayWithTheBallRelaxationIsRecordedAndValid) {
  ASSERT_NE(ray->entry, nullptr);
  ASSERT_EQ(ray->entry->status, ProofStatus::proved) << ray->entry->note;
  EXPECT_NE(ray->entry->method.find("over the ray"), std::string::npos) << ray->entry->method;
  EXPECT_NE(ray->entry->method.find("relaxed to the kb ball"), std::string::npos) << ray->entry->method;
  const nlohmann::json j = file(ray);
  EXPECT_EQ(j["symmetry"], "rotations");
  EXPECT_EQ(j["domain"][0][0], "0/1");
  EXPECT_EQ(j["domain"][0][1], "2/1");
  EXPECT_EQ(j["domain"][1][0], "0/1");
  EXPECT_EQ(j["domain"][1][1], "0/1");
  EXPECT_EQ(j["domain"][2][0], "-" + j["domain"][2][1].get<std::string>());
  EXPECT_EQ(j["domain"][3][0], "0/1");
  const proofcheck::ProofCheck c = proofcheck::check_proof(j, "thm6.everywhere.json");
  EXPECT_EQ(c.verdict, proofcheck::ProofVerdict::valid) << c.reason;
  EXPECT_EQ(c.symmetry_group, "rotations");
  // Far fewer boxes than the wedge (3 position coordinates instead of 4).
  EXPECT_LT(c.boxes, proofcheck::check_proof(file(wedge), "w.json").boxes);
  // The relaxation does not read U_ad: an asymmetric v_box in the file leaves the proof valid (it proves the
  // claim for every U_ad inside the k_b ball's box) ...
  EXPECT_EQ(recheck_after(j, [](nlohmann::json& f) { f["constants"]["v_box"][0][1] = "1/4"; }).verdict,
            proofcheck::ProofVerdict::valid);
  // ... but the claim must be listed, and the domain must be the ray's.
  expect_refused(recheck_after(j,
                               [](nlohmann::json& f) {
                                 f["claim"] = "prop2.boundary";
                                 f["domain"].erase(3);
                               }),
                 "not on the checker's list");
  expect_refused(recheck_after(j, [](nlohmann::json& f) { f["domain"][3][0] = f["domain"][2][0]; }),
                 "domain coordinate 3 is not the claim's");
  expect_refused(recheck_after(j, [](nlohmann::json& f) { f["symmetry"] = "square"; }),
                 "domain coordinate 1 is not the claim's");
}

TEST_F(ReducedProof, TheCheckerRejectsAReductionItCannotVerify) {
  for (const SmallProof* p : {wedge, quadrant}) {
    // U_ad no longer symmetric about the y axis.
    expect_refused(recheck_after(file(p), [](nlohmann::json& j) { j["constants"]["v_box"][0][1] = "1/4"; }),
                   "needs U_ad");
    // A claim not on the list.
    expect_refused(recheck_after(file(p),
                                 [](nlohmann::json& j) {
                                   j["claim"] = "thm5.inclusion";
                                   j["method"] = "box";
                                 }),
                   "not on the checker's list");
    // A group the checker does not know.
    expect_refused(recheck_after(file(p), [](nlohmann::json& j) { j["symmetry"] = "hexagonal"; }),
                   "not one the checker knows");
    // The reduced domain without the symmetry: the boxes do not cover the claim's domain.
    expect_refused(recheck_after(file(p), [](nlohmann::json& j) { j.erase("symmetry"); }),
                   "domain coordinate 0 is not the claim's");
    expect_refused(recheck_after(file(p), [](nlohmann::json& j) { j["symmetry"] = "none"; }),
                   "domain coordinate 0 is not the claim's");
    // The symmetry with a domain that is not its region's box.
    expect_refused(recheck_after(file(p), [](nlohmann::json& j) { j["domain"][1][0] = "1/2"; }),
                   "domain coordinate 1 is not the claim's");
  }
  // The square's group needs a square U_ad: a symmetric rectangle is not enough.
  expect_refused(recheck_after(file(wedge),
                               [](nlohmann::json& j) {
                                 j["constants"]["v_box"][1] = {"-1/4", "1/4"};
                               }),
                 "needs U_ad a square");
  // The quadrant's group claimed for the wedge's boxes: its boxes above the diagonal lose their hypothesis.
  expect_refused(recheck_after(file(wedge), [](nlohmann::json& j) { j["symmetry"] = "axes"; }), "does not exist");
  // The wedge claimed for the quadrant's rectangle.
  expect_refused(recheck_after(file(quadrant), [](nlohmann::json& j) { j["symmetry"] = "square"; }),
                 "needs U_ad a square");
}

TEST(Symmetry, AnAsymmetricBoxIsDecidedOverTheWholeDomain) {
  const SmallProof p = small_proof({Vec2(-0.5, -0.5), Vec2(0.375, 0.5)});
  ASSERT_NE(p.entry, nullptr);
  ASSERT_EQ(p.entry->status, ProofStatus::proved) << p.entry->note;
  EXPECT_EQ(p.entry->method.find("symmetr"), std::string::npos) << p.entry->method;
  const nlohmann::json j = proof_json(p.cert, *p.entry);
  EXPECT_EQ(j["symmetry"], "none");
  EXPECT_EQ(j["domain"][0][0], "-2/1");
  EXPECT_EQ(proofcheck::check_proof(j, "full.json").verdict, proofcheck::ProofVerdict::valid);
  // Claiming a reduction for it is rejected before the boxes are looked at.
  for (const char* group : {"axes", "square"}) {
    nlohmann::json k = j;
    k["symmetry"] = group;
    expect_refused(proofcheck::check_proof(k, "full.json"), "needs U_ad");
  }
}

}  // namespace
}  // namespace relsafe::certify
