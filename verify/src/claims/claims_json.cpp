#include "relsafe/verify/claims_json.hpp"

#include "relsafe/verify/claims.hpp"
#include "relsafe/verify/exact.hpp"
#include "relsafe/verify/verify_info.hpp"
#include "relsafe/version.hpp"

namespace relsafe::verify {

nlohmann::json exact_sides_json(const ExactSides& s) {
  return {{"name", s.name},
          {"lhs", s.lhs},
          {"rhs", s.rhs},
          {"lhs_approx", s.lhs_approx},
          {"rhs_approx", s.rhs_approx},
          {"holds", s.holds},
          {"by_construction", s.by_construction}};
}

nlohmann::json markov_json(const MarkovReport& m, const std::optional<ExactTwoPointTail>& ex) {
  nlohmann::json j = {
      {"moments", {{"m1", m.m1}, {"m2", m.m2}, {"source", m.moments_source}}},
      {"expected_gamma1", m.expected_gamma1},
      {"z_star", m.z},
      {"r_threshold", m.r_threshold},
      {"markov_bound", m.markov_bound},
      {"eta_half", m.eta_half},
      {"gaussian",
       {{"probability", m.gaussian.value},
        {"error_bound", m.gaussian.error_bound},
        {"covariance", {{m.covariance(0, 0), m.covariance(0, 1)}, {m.covariance(1, 0), m.covariance(1, 1)}}},
        {"covariance_source", m.covariance_source},
        {"mean_norm", m.gaussian_m1}}},
      {"worst_case",
       {{"probability", m.worst_case.sup},
        {"regime", m.worst_case.regime},
        {"extremal",
         {{"low", m.worst_case.extremal.low},
          {"high", m.worst_case.extremal.high},
          {"p_high", m.worst_case.extremal.p_high}}}}},
      {"worst_case_gaussian_moments",
       {{"probability", m.worst_case_gaussian_moments.sup}, {"regime", m.worst_case_gaussian_moments.regime}}},
      {"worst_case_bounded_moments", m.worst_case_bounded},
      {"conservatism", {{"worst_case", m.conservatism_worst_case}, {"gaussian", m.conservatism_gaussian}}}};
  if (ex)
    j["exact_two_point"] = {
        {"a", ex->a}, {"q", ex->q}, {"probability", ex->probability}, {"exceeds_eta_half", ex->exceeds_bound}};
  return j;
}

nlohmann::json claim_result_json(const Claim& claim, const ClaimResult& r) {
  nlohmann::json j;
  j["id"] = claim_name(r.id);
  j["robot"] = r.robot;
  j["statement"] = claim.statement;
  j["verdict"] = verdict_name(r.verdict);
  j["max_violation"] = r.max_violation ? nlohmann::json(*r.max_violation) : nlohmann::json(nullptr);
  j["max_violation_exact"] = r.exact ? nlohmann::json(r.exact->violation_exact) : nlohmann::json(nullptr);
  j["exact_checked"] = r.max_violation_is_exact;
  nlohmann::json w = nlohmann::json::object();
  if (!r.witness.empty()) {
    const std::vector<double> x = approximations(r.witness);
    for (const auto& [name, value] : named_values(claim, x)) w[name] = value;
  }
  j["witness"] = w;
  if (r.exact) {
    nlohmann::json we = nlohmann::json::object();
    for (const auto& [name, value] : r.exact->quantities) we[name] = value;
    j["witness_exact"] = we;
    nlohmann::json co = nlohmann::json::object();
    for (std::size_t i = 0; i < claim.variables.size() && i < r.exact->coordinates.size(); ++i)
      co[claim.variables[i].name] = r.exact->coordinates[i];
    j["coordinates_exact"] = co;
    nlohmann::json hs = nlohmann::json::array();
    for (const auto& h : r.exact->hypotheses) hs.push_back(exact_sides_json(h));
    j["hypotheses"] = hs;
    j["conclusion"] = exact_sides_json(r.exact->conclusion);
    j["algebraic"] = r.exact->algebraic;
  }
  j["evaluations"] = r.evaluations;
  j["exact_checks"] = r.exact_checks;
  j["seconds"] = r.seconds;
  j["found_by"] = r.found_by;
  j["stopped_by"] = r.stopped_by;
  j["seed"] = r.seed;
  if (!r.note.empty()) j["note"] = r.note;
  if (r.markov) j["markov"] = markov_json(*r.markov, r.markov_exact);
  if (r.tightest_gamma_h) {
    const LipschitzEstimate& L = *r.tightest_gamma_h;
    j["tightest_gamma_h"] = {{"separations", L.separations},
                             {"ratios", L.ratios},
                             {"lower_bound", L.tightest},
                             {"grows_without_bound", L.grows_without_bound}};
  }
  return j;
}

nlohmann::json falsify_json(const ParameterSet& ps, const std::string& parameter_file, const FalsifierOptions& fo,
                            double time_budget, std::span<const ClaimResult> results) {
  std::vector<Claim> claims;
  for (const auto& r : results) claims.push_back(make_claim(r.id, ps, r.robot));
  nlohmann::json j;
  j["tool"] = "relsafe";
  j["version"] = kVersion;
  j["command"] = "falsify";
  j["schema"] = "docs/claims.md#json-output";
  j["parameter_set"] = {{"name", ps.name}, {"file", parameter_file}};
  j["seed"] = fo.seed;
  j["budget"] = fo.budget;
  j["time_budget"] = time_budget;
  j["claim_seed_rule"] = "claim k of the DESIGN.md order, robot i: relsafe::run_seed(seed, 2k + i - 1)";
  j["backends"] = backend_versions();
  j["ipopt"] = fo.use_ipopt;
  if (fo.covariance)
    j["covariance"] = {{(*fo.covariance)(0, 0), (*fo.covariance)(0, 1)},
                       {(*fo.covariance)(1, 0), (*fo.covariance)(1, 1)}};
  nlohmann::json arr = nlohmann::json::array();
  for (std::size_t k = 0; k < results.size(); ++k) arr.push_back(claim_result_json(claims[k], results[k]));
  j["claims"] = arr;
  return j;
}

nlohmann::json counterexample_json(const Counterexample& cx, const ParameterSet& ps, const std::string& parameter_file,
                                   std::uint64_t seed, long budget, double time_budget) {
  nlohmann::json j;
  j["tool"] = "relsafe";
  j["version"] = kVersion;
  j["command"] = "counterexample";
  j["parameter_set"] = {{"name", ps.name}, {"file", parameter_file}};
  j["claim"] = claim_name(cx.claim.id);
  j["robot"] = cx.claim.robot;
  j["seed"] = seed;
  j["budget"] = budget;
  j["time_budget"] = time_budget;
  j["found"] = cx.found;
  j["truth_in_safe_set"] = cx.truth_in_safe_set;
  j["search"] = claim_result_json(cx.claim, cx.search);
  nlohmann::json inst = nlohmann::json::object();
  for (const auto& [name, value] : cx.exact.quantities) inst[name] = value;
  j["instance"] = inst;
  nlohmann::json hs = nlohmann::json::array();
  for (const auto& h : cx.exact.hypotheses) hs.push_back(exact_sides_json(h));
  j["hypotheses"] = hs;
  j["conclusion"] = exact_sides_json(cx.exact.conclusion);
  j["violation"] = cx.exact.violation_exact;
  if (!cx.note.empty()) j["note"] = cx.note;
  return j;
}

}  // namespace relsafe::verify
