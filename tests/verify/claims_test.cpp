// claims.hpp / claim_functions.hpp: the claim ids of DESIGN.md, claims as data, the circle chart,
// exact derivatives of the claim functions (dual numbers vs central differences), one source of
// truth (a claim's admission is the core family's half-plane), and RapidCheck properties: random
// instances of the claims that are theorems satisfy their conclusion, checked exactly.
#include "relsafe/verify/claims.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "dual.hpp"  // internal (verify/src): the falsifier's derivatives
#include "relsafe/sim/input_error.hpp"
#include "relsafe/testing/checkers.hpp"
#include "relsafe/verify/exact.hpp"
#include "relsafe/verify/testing/generators.hpp"
#include "relsafe/testing/bundled.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::verify;
namespace vt = relsafe::verify::testing;

using relsafe::testing::bundled;

TEST(ClaimIds, ExactlyTheIdsOfDesignMd) {
  const std::set<std::string> expected{
      "lipschitz.linear",      "lipschitz.squared",     "thm5.inclusion",   "cor1.boundary",
      "cor1.everywhere",       "prop1.boundary",        "prop1.everywhere", "prop2.boundary",
      "prop2.everywhere",      "thm5.boundary",         "thm5.everywhere",  "thm6.boundary",
      "thm6.everywhere",       "thm6.markov",           "thm5.decrease",    "thm5_decay.boundary",
      "thm5_decay.everywhere", "thm5_decay.decrease",   "cor1.sampled",     "prop1.sampled",
      "prop2.sampled",         "thm5.sampled",          "thm6.sampled",     "activation.range",
      "centralized.boundary",  "centralized.everywhere"};
  std::set<std::string> got;
  for (ClaimId id : all_claim_ids()) {
    const std::string name(claim_name(id));
    got.insert(name);
    ASSERT_TRUE(claim_from_name(name).has_value());
    EXPECT_EQ(*claim_from_name(name), id);
  }
  EXPECT_EQ(got, expected);
  EXPECT_FALSE(claim_from_name("prop3.boundary").has_value());
  EXPECT_NE(claim_list().find("thm6.markov"), std::string::npos);
}

TEST(Claims, DataAgreesWithTheTemplatedFunctions) {
  const ParameterSet ps = bundled("thesis-4.4");
  for (ClaimId id : all_claim_ids()) {
    const Claim c = make_claim(id, ps);
    SCOPED_TRACE(std::string(claim_name(id)));
    EXPECT_FALSE(c.statement.empty());
    EXPECT_FALSE(c.conclusion.empty());
    if (id == ClaimId::thm6_markov) {
      EXPECT_TRUE(c.variables.empty());
      continue;
    }
    ASSERT_EQ(static_cast<int>(c.variables.size()), claim_dimension(id));
    std::vector<double> mid;
    for (const auto& v : c.variables) {
      EXPECT_LE(v.lo, v.hi) << v.name;
      mid.push_back(0.5 * (v.lo + v.hi));
    }
    const ClaimValues<double> vals = evaluate(c, mid);
    EXPECT_EQ(vals.num_hypotheses, static_cast<int>(c.hypotheses.size()));
    EXPECT_EQ(vals.num_quantities, static_cast<int>(c.quantity_names.size()));
  }
}

TEST(Claims, StatementsCiteTheThesis) {
  const ParameterSet ps = bundled("example1");
  EXPECT_NE(make_claim(ClaimId::cor1_boundary, ps).statement.find("(4.19)"), std::string::npos);
  EXPECT_NE(make_claim(ClaimId::cor1_everywhere, ps).statement.find("(4.5)"), std::string::npos);
  EXPECT_NE(make_claim(ClaimId::thm5_inclusion, ps).statement.find("(4.11)"), std::string::npos);
  EXPECT_NE(make_claim(ClaimId::thm5_boundary, ps).statement.find("(4.12)"), std::string::npos);
  EXPECT_NE(make_claim(ClaimId::thm6_everywhere, ps).statement.find("(5.17)"), std::string::npos);
  EXPECT_NE(make_claim(ClaimId::lipschitz_linear, ps).statement.find("2.4.1"), std::string::npos);
}

TEST(Claims, ErrorRadiusIsGammaOrTheIssBound) {
  ParameterSet ps = bundled("thesis-4.4");
  ps.gamma = {0.3, 0.2};
  ps.w = {0.4, 0.6};
  EXPECT_EQ(claim_constants(ClaimId::prop2_boundary, ps, 1).error_radius, 0.3);
  EXPECT_EQ(claim_constants(ClaimId::prop2_boundary, ps, 2).error_radius, 0.2);
  EXPECT_EQ(claim_constants(ClaimId::prop2_boundary, ps, 2).condition.w, 0.6);
  EXPECT_EQ(claim_constants(ClaimId::thm6_everywhere, ps, 1).error_radius, 0.3);
  EXPECT_EQ(claim_constants(ClaimId::thm5_boundary, ps, 1).error_radius, ps.iss_M);
  EXPECT_EQ(claim_constants(ClaimId::thm5_inclusion, ps, 1).error_radius, ps.iss_M);
  EXPECT_EQ(distinct_robots(ps), (std::vector<int>{1, 2}));
  EXPECT_EQ(distinct_robots(bundled("thesis-4.4")), (std::vector<int>{1}));
}

TEST(Claims, ScenarioFilesShareTheParameterSetSchema) {
  const ParameterSet from_scenario =
      load_parameter_set_or_scenario(relsafe::testing::example_path("scenarios/s442_cor1_vs_prop2.yaml"));
  const ParameterSet direct = bundled("thesis-4.4");
  EXPECT_EQ(from_scenario.R, direct.R);
  EXPECT_EQ(from_scenario.kb, direct.kb);
  EXPECT_EQ(from_scenario.gamma, direct.gamma);
  EXPECT_THROW(load_parameter_set_or_scenario("/nonexistent/params.yaml"), InputError);
}

TEST(CirclePoint, CoversTheCircleContinuously) {
  const double r = 1.0;
  Vec2 prev = circle_point(-2.0, r);
  EXPECT_NEAR((prev - Vec2(-1.0, 0.0)).norm(), 0.0, 1e-15);
  for (int k = 1; k <= 4000; ++k) {
    const double c = -2.0 + 4.0 * k / 4000.0;
    const Vec2 p = circle_point(c, r);
    EXPECT_NEAR(p.norm(), r, 1e-15);
    EXPECT_LT((p - prev).norm(), 0.01) << "jump at c = " << c;
    prev = p;
  }
  EXPECT_NEAR((circle_point(2.0, r) - Vec2(-1.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((circle_point(0.0, r) - Vec2(1.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((circle_point(1.0, r) - Vec2(0.0, 1.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((circle_point(-1.0, r) - Vec2(0.0, -1.0)).norm(), 0.0, 1e-15);
}

RC_GTEST_PROP(CirclePoint, BoundaryCoordinatesInvertTheChart, ()) {
  const double th = *relsafe::testing::heading();
  const Vec2 p(std::cos(th), std::sin(th));
  const std::vector<double> x = vt::boundary_coordinates(p, Vec2::Zero(), Vec2::Zero());
  RC_ASSERT(x[0] >= -2.0 && x[0] <= 2.0);
  RC_ASSERT((circle_point(x[0], 1.0) - p).norm() < 1e-12);
}

// ---- exact derivatives ----
template <class D>
std::vector<D> seeded(const std::vector<double>& x) {
  std::vector<D> out;
  for (std::size_t i = 0; i < x.size(); ++i) out.push_back(D::variable(x[i], static_cast<int>(i)));
  return out;
}

/// Every side of every inequality of `claim` as one vector function of the coordinates.
Eigen::VectorXd sides(const Claim& claim, const Eigen::VectorXd& xv) {
  const std::vector<double> x(xv.data(), xv.data() + xv.size());
  const ClaimValues<double> v = evaluate(claim, x);
  Eigen::VectorXd out(2 * v.num_hypotheses + 2);
  for (int i = 0; i < v.num_hypotheses; ++i) {
    out(2 * i) = v.hypotheses[static_cast<std::size_t>(i)].lhs;
    out(2 * i + 1) = v.hypotheses[static_cast<std::size_t>(i)].rhs;
  }
  out(2 * v.num_hypotheses) = v.conclusion.lhs;
  out(2 * v.num_hypotheses + 1) = v.conclusion.rhs;
  return out;
}

RC_GTEST_PROP(ClaimDerivatives, DualGradientsMatchCentralDifferences, ()) {
  const ParameterSet ps = *vt::parameter_set();
  const auto ids = all_claim_ids();
  const ClaimId id = ids[static_cast<std::size_t>(*relsafe::testing::uniform_index(static_cast<int>(ids.size())))];
  RC_PRE(id != ClaimId::thm6_markov);
  const Claim claim = make_claim(id, ps);
  std::vector<double> x;
  for (const auto& v : claim.variables)
    x.push_back(v.lo + (v.hi - v.lo) * (0.1 + 0.8 * *relsafe::testing::real_in(0.0, 1.0)));
  // Stay away from the kinks (max{·,0} of Prop 1, |·| and √ at p = q, the chart seams at c = ±1).
  const ClaimValues<double> v0 = evaluate(claim, x);
  if (claim_form(id) == ClaimForm::boundary) RC_PRE(std::abs(std::abs(x[0]) - 1.0) > 1e-3);
  if (claim_form(id) == ClaimForm::lipschitz_linear || claim_form(id) == ClaimForm::lipschitz_squared)
    RC_PRE(std::abs(barrier_h(Vec2(x[0], x[1]), ps.R) - barrier_h(Vec2(x[2], x[3]), ps.R)) > 1e-3);
  if (claim_family(id) == Family::prop1 && claim_dimension(id) == 6)
    RC_PRE(std::abs(Vec2(x[0], x[1]).norm() - ps.gamma[0]) > 1e-3);
  if (claim_family(id) == Family::prop1 && claim_dimension(id) == 5)
    RC_PRE(std::abs(v0.quantities[0].norm() - ps.gamma[0]) > 1e-3);

  if (claim_family(id) == Family::prop1 && claim_form(id) == ClaimForm::sampled)
    RC_PRE(std::abs(Vec2(x[0], x[1]).norm() - ps.gamma[0]) > 1e-3);
  using D = verify::detail::Dual<7>;
  const std::vector<D> xd = seeded<D>(x);
  const ClaimValues<D> vd = evaluate_claim<D>(id, claim.constants.cast<D>(), claim.options, xd.data());
  const Eigen::VectorXd x0 = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
  const Eigen::MatrixXd J_num = relsafe::testing::central_difference_jacobian(
      [&](const Eigen::VectorXd& xv) { return sides(claim, xv); }, x0, 1e-6);
  Eigen::MatrixXd J_dual(J_num.rows(), J_num.cols());
  for (int i = 0; i < vd.num_hypotheses; ++i) {
    J_dual.row(2 * i) = vd.hypotheses[static_cast<std::size_t>(i)].lhs.d.head(J_num.cols()).transpose();
    J_dual.row(2 * i + 1) = vd.hypotheses[static_cast<std::size_t>(i)].rhs.d.head(J_num.cols()).transpose();
  }
  J_dual.row(2 * vd.num_hypotheses) = vd.conclusion.lhs.d.head(J_num.cols()).transpose();
  J_dual.row(2 * vd.num_hypotheses + 1) = vd.conclusion.rhs.d.head(J_num.cols()).transpose();
  RELSAFE_RC_CHECK(relsafe::testing::matrices_close(J_dual, J_num, 1e-5));
}

RC_GTEST_PROP(ClaimDerivatives, Dual2HessianMatchesDifferencesOfTheGradient, ()) {
  const ParameterSet ps = *vt::parameter_set();
  const Claim claim = make_claim(ClaimId::prop2_everywhere, ps);
  std::vector<double> x;
  for (const auto& v : claim.variables) x.push_back(v.lo + (v.hi - v.lo) * *relsafe::testing::real_in(0.1, 0.9));
  using D1 = verify::detail::Dual<6>;
  using D2 = verify::detail::Dual2<6>;
  auto grad_of_admission = [&](const Eigen::VectorXd& xv) -> Eigen::VectorXd {
    const std::vector<double> xs(xv.data(), xv.data() + xv.size());
    const std::vector<D1> xd = seeded<D1>(xs);
    const ClaimValues<D1> v = evaluate_claim<D1>(claim.id, claim.constants.cast<D1>(), claim.options, xd.data());
    const auto& s = v.hypotheses[4];  // F admits v at p_hat
    return (s.lhs - s.rhs).d;
  };
  const std::vector<D2> xd2 = seeded<D2>(x);
  const ClaimValues<D2> v2 = evaluate_claim<D2>(claim.id, claim.constants.cast<D2>(), claim.options, xd2.data());
  const Eigen::MatrixXd H = (v2.hypotheses[4].lhs - v2.hypotheses[4].rhs).H;
  const Eigen::VectorXd x0 = Eigen::Map<const Eigen::VectorXd>(x.data(), 6);
  const Eigen::MatrixXd H_num = relsafe::testing::central_difference_jacobian(grad_of_admission, x0, 1e-6);
  RELSAFE_RC_CHECK(relsafe::testing::matrices_close(H, H_num, 1e-6));
  RELSAFE_RC_CHECK(relsafe::testing::matrices_close(H, H.transpose(), 1e-14));
}

TEST(ClaimFunctions, AdmissionIsTheCoreFamilyHalfPlane) {
  // One source of truth: the hypothesis "F admits v at p_hat" has exactly the core's half-plane sides.
  const ParameterSet ps = bundled("thesis-4.4");
  for (ClaimId id : {ClaimId::cor1_everywhere, ClaimId::prop1_everywhere, ClaimId::prop2_everywhere,
                     ClaimId::thm5_everywhere, ClaimId::thm6_everywhere}) {
    const Claim c = make_claim(id, ps);
    const std::vector<double> x{1.3, -0.4, 0.1, 0.05, 0.2, -0.3};
    const ClaimValues<double> v = evaluate(c, x);
    const HalfPlane<double> hp = family_halfplane(claim_family(id), Vec2(1.3, -0.4), c.constants.condition);
    EXPECT_EQ(v.hypotheses[4].lhs, hp.a.dot(Vec2(0.2, -0.3))) << claim_name(id);
    EXPECT_EQ(v.hypotheses[4].rhs, hp.b) << claim_name(id);
    const HalfPlane<double> at_truth = cor1_halfplane(Vec2(Vec2(1.3, -0.4) + Vec2(0.1, 0.05)), c.constants.condition);
    EXPECT_EQ(v.conclusion.rhs, at_truth.b);
  }
}

// ---- the claims that are theorems hold at random instances (checked exactly) ----
void theorem_property(ClaimId id) {
  const ParameterSet ps = *vt::parameter_set();
  const int robot = 1 + *relsafe::testing::uniform_index(2);
  const Claim claim = make_claim(id, ps, robot);
  const std::vector<double> x = *vt::claim_instance(claim);
  const ExactEvaluation ev = evaluate_exactly(claim, x);
  RC_PRE(ev.hypotheses_hold);  // rounding may put a double draw just outside; those say nothing
  RC_CLASSIFY(ev.violation > -1e-3, "near the bound");
  RC_ASSERT(!ev.violated);
}

RC_GTEST_PROP(TheoremClaims, Prop1BoundaryHolds, ()) { theorem_property(ClaimId::prop1_boundary); }
RC_GTEST_PROP(TheoremClaims, Prop1EverywhereHolds, ()) { theorem_property(ClaimId::prop1_everywhere); }
RC_GTEST_PROP(TheoremClaims, Prop2BoundaryHolds, ()) { theorem_property(ClaimId::prop2_boundary); }

RC_GTEST_PROP(TheoremClaims, LipschitzLinearHoldsWithTwiceRhoMax, ()) {
  const ParameterSet ps = *vt::parameter_set();  // γ_h = 2 ρ_max
  const Claim claim = make_claim(ClaimId::lipschitz_linear, ps);
  const std::vector<double> x = *vt::claim_instance(claim);
  const ExactEvaluation ev = evaluate_exactly(claim, x);
  RC_PRE(ev.hypotheses_hold);
  RC_ASSERT(!ev.violated);
}

RC_GTEST_PROP(TheoremClaims, InclusionHoldsWhenTheIssBoundIsLargeEnough, ()) {
  // (4.11) ⇒ (4.2) with |e| <= M holds iff M(2γ_h − 1) ≥ 4R (worst case: p̂ on ∂Ĉ, e towards the origin).
  ParameterSet ps = *vt::parameter_set();
  ps.gamma_h = *relsafe::testing::real_in(1.0, 20.0);
  ps.iss_M = 4.0 * ps.R / (2.0 * ps.gamma_h - 1.0) * *relsafe::testing::real_in(1.0, 3.0);
  const Claim claim = make_claim(ClaimId::thm5_inclusion, ps);
  const std::vector<double> x = *vt::claim_instance(claim);
  const ExactEvaluation ev = evaluate_exactly(claim, x);
  RC_PRE(ev.hypotheses_hold);
  RC_ASSERT(!ev.violated);
}

RC_GTEST_PROP(Generators, InstancesSatisfyTheHypotheses, ()) {
  const ParameterSet ps = *vt::parameter_set();
  const auto ids = all_claim_ids();
  const ClaimId id = ids[static_cast<std::size_t>(*relsafe::testing::uniform_index(static_cast<int>(ids.size())))];
  RC_PRE(id != ClaimId::thm6_markov);
  const Claim claim = make_claim(id, ps);
  const std::vector<double> x = *vt::claim_instance(claim);
  RC_ASSERT(vt::check_claim(claim, x, 0.0).hypotheses_hold);
}

RC_GTEST_PROP(Generators, AdmittedInputsAreAdmissibleAndAdmitted, ()) {
  const ParameterSet ps = *vt::parameter_set();
  const Vec2 p_hat = *relsafe::testing::position_in_disk(3.0);
  const auto fams = {Family::cor1, Family::prop1, Family::prop2, Family::thm5, Family::thm6, Family::thm5_decay};
  const Family f = *(fams.begin() + *relsafe::testing::uniform_index(6));
  const HalfPlane<double> hp = family_halfplane(f, p_hat, ps.condition_params(0));
  const std::optional<Vec2> v = *vt::admitted_input(hp, ps.limits.v, ps.kb);
  const std::optional<Vec2> best = vt::most_admissible_input(hp.a, ps.limits.v, ps.kb);
  RC_ASSERT(best.has_value());
  // The most admissible input is no worse than any sampled admissible one.
  const Vec2 w = *vt::admissible_input(ps.limits.v, ps.kb);
  RC_ASSERT(hp.a.dot(*best) <= hp.a.dot(w) + 1e-12);
  RC_ASSERT(v.has_value() == (hp.a.dot(*best) <= hp.b));
  if (v) {
    RC_ASSERT(ps.limits.v.contains(*v));
    RC_ASSERT(v->norm() <= ps.kb * (1 + 1e-12));
    RC_ASSERT(hp.a.dot(*v) <= hp.b + 1e-12 * (1 + std::abs(hp.b)));
  }
}

}  // namespace
