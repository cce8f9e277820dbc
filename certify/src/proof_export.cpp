#include "relsafe/certify/proof_export.hpp"

#include <fmt/format.h>

#include <sstream>

#include "relsafe/verify/exact_rational.hpp"

#include "exact_polynomial.hpp"

namespace relsafe::certify {

namespace {

std::string rational(double x) {
  std::ostringstream os;
  os << verify::exact_rational(x);
  return os.str();
}
/// A double as a C99 hexadecimal literal: exact, and converted exactly by the checker.
std::string hex(double x) { return fmt::format("{:a}", x + 0.0); }

/// The method of a proof that is not exportable: the certificate's text up to its first ':' or ','.
std::string method_kind(const std::string& method) {
  const auto cut = method.find_first_of(":,");
  return method.substr(0, cut);
}

nlohmann::json constants_json(const ClaimProof& p) {
  const ConditionParams<double>& c = p.constants.condition;
  nlohmann::json k = {{"R", rational(c.R)},         {"alpha", rational(c.alpha)}, {"w", rational(c.w)},
                      {"gamma", rational(c.gamma)}, {"kb", rational(c.kb)},       {"eta", rational(c.eta)},
                      {"M", rational(c.M)},         {"Mdot", rational(c.Mdot)},   {"gamma_h", rational(c.gamma_h)},
                      {"m1", rational(c.m1)},       {"m2", rational(c.m2)}};
  return {{"condition", k},
          {"error_radius", rational(p.constants.error_radius)},
          {"speed_bound", rational(p.constants.speed_bound)},
          {"rho_max", rational(p.constants.rho_max)},
          {"share_hold_time", rational(p.constants.share_hold_time)},
          {"activation_range", rational(p.constants.activation_range)},
          {"truth_in_safe_set", p.options.truth_in_safe_set},
          {"v_box", nlohmann::json::array({nlohmann::json::array({rational(p.v_box.lo(0)), rational(p.v_box.hi(0))}),
                                           nlohmann::json::array({rational(p.v_box.lo(1)), rational(p.v_box.hi(1))})})},
          {"Ts", rational(p.Ts)}};
}

/// The split tree in depth-first order, low part first: [coordinate, "at"] for a split, the leaf's box
/// index for a leaf (the boxes array lists the leaves in this order).
nlohmann::json tree_json(const ProofRecord& r) {
  nlohmann::json tree = nlohmann::json::array();
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const ProofNode& n = r.nodes[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    if (n.coordinate < 0) {
      tree.push_back(n.leaf);
      continue;
    }
    tree.push_back(nlohmann::json::array({n.coordinate, hex(n.at)}));
    stack.push_back(n.high);
    stack.push_back(n.low);
  }
  return tree;
}

nlohmann::json boxes_json(const ProofRecord& r, const std::vector<std::string>& hypothesis_names) {
  // The leaves' boxes, from the tree (the record keeps only the splits).
  std::vector<std::vector<double>> lo(r.leaves.size()), hi(r.leaves.size());
  struct Item {
    int node;
    std::vector<double> lo, hi;
  };
  std::vector<Item> stack{{0, r.lo, r.hi}};
  while (!stack.empty()) {
    Item it = std::move(stack.back());
    stack.pop_back();
    const ProofNode& n = r.nodes[static_cast<std::size_t>(it.node)];
    if (n.coordinate < 0) {
      lo[static_cast<std::size_t>(n.leaf)] = it.lo;
      hi[static_cast<std::size_t>(n.leaf)] = it.hi;
      continue;
    }
    Item low = it, high = std::move(it);
    low.node = n.low;
    low.hi[static_cast<std::size_t>(n.coordinate)] = n.at;
    high.node = n.high;
    high.lo[static_cast<std::size_t>(n.coordinate)] = n.at;
    stack.push_back(std::move(high));
    stack.push_back(std::move(low));
  }
  nlohmann::json boxes = nlohmann::json::array();
  for (std::size_t i = 0; i < r.leaves.size(); ++i) {
    const ProofLeaf& l = r.leaves[i];
    nlohmann::json b;
    b["lo"] = nlohmann::json::array();
    b["hi"] = nlohmann::json::array();
    for (std::size_t j = 0; j < lo[i].size(); ++j) {
      b["lo"].push_back(hex(lo[i][j]));
      b["hi"].push_back(hex(hi[i][j]));
    }
    if (l.hypothesis >= 0) {
      b["discharged_by"] = "hypothesis";
      b["hypothesis"] = l.hypothesis;
      b["hypothesis_name"] = hypothesis_names.at(static_cast<std::size_t>(l.hypothesis));
    } else {
      b["discharged_by"] = "conclusion";
    }
    b["form"] = l.mean_value ? "mean-value" : "natural";
    b["bound"] = hex(l.bound);
    if (l.lambda) b["lambda"] = hex(*l.lambda);
    boxes.push_back(std::move(b));
  }
  return boxes;
}

/// Names of the hypotheses of the function the proof discharges boxes of.
std::vector<std::string> hypothesis_names(const ClaimProof& p) {
  const int n = static_cast<int>(p.record.lo.size());
  std::vector<double> mid(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    mid[static_cast<std::size_t>(i)] =
        0.5 * (p.record.lo[static_cast<std::size_t>(i)] + p.record.hi[static_cast<std::size_t>(i)]);
  verify::ClaimValues<double> v;
  if (p.kind == "box") {
    v = verify::evaluate_claim(p.id, p.constants, p.options, mid.data());
  } else if (p.kind == "duality") {
    v = dual_claim(p.id, p.options, p.constants, p.v_box, 0.0, mid.data());
  } else {
    v = feasibility_claim(p.family, p.constants.condition, p.v_box, p.constants.rho_max, 2.0 * p.constants.condition.R,
                          true, mid.data());
  }
  if (p.kind != "qp-feasible") add_symmetry_hypothesis(v, p.symmetry, mid.data());
  std::vector<std::string> names;
  for (int i = 0; i < v.num_hypotheses; ++i) names.emplace_back(v.hypotheses[static_cast<std::size_t>(i)].name);
  return names;
}

/// An exact proof's data (ClaimProof: assumption, markov, exact-multipliers); every number exact.
void exact_proof_json(nlohmann::json& j, const Certificate& cert, const ClaimProof& p) {
  if (!p.lemmas.empty()) {  // a `.sampled` claim: each robot's share lemma, with its own proof
    j["constants"] = constants_json(p);
    j["inequality"] =
        "each robot's share lemma 2 T p^T v <= w h(p) with T >= Ts (or the everywhere form p^T v <= w alpha h(p) with "
        "2 alpha Ts <= 1), the truth in C; the two lemmas sum to h(p(tau)) >= 0 for tau in [0, Ts]";
    j["lemmas"] = nlohmann::json::array();
    for (const auto& lemma : p.lemmas) j["lemmas"].push_back(proof_json(cert, *lemma));
    j["margin"] = "0";
    return;
  }
  if (p.assumption) {
    const AssumptionResult& a = *p.assumption;
    if (!a.kb.empty()) {  // assumption.kb_ball
      j["inequality"] = "every corner v of U_ad has |v|^2 <= kb^2 (U_ad is their convex hull, the ball is convex)";
      j["inputs"] = {{"kb", a.kb},
                     {"v_box", nlohmann::json::array({nlohmann::json::array({a.v_box[0][0], a.v_box[0][1]}),
                                                      nlohmann::json::array({a.v_box[1][0], a.v_box[1][1]})})}};
      j["kb2"] = a.kb2;
      j["corners"] = nlohmann::json::array();
      for (const AssumptionResult::Corner& c : a.corners)
        j["corners"].push_back({{"v", nlohmann::json::array({c.x, c.y})}, {"norm2", c.norm2}});
    } else {  // assumption.weights
      j["inequality"] = "w1 + w2 = 1";
      j["inputs"] = {{"w1", a.w1}, {"w2", a.w2}, {"read_as", a.read_as}};
      j["sum"] = a.sum;
    }
    j["margin"] = a.margin_exact;
    return;
  }
  j["constants"] = constants_json(p);
  if (p.markov) {
    const MarkovMargin& m = *p.markov;
    j["inequality"] =
        "P(Gamma1 > z*) <= E Gamma1 / z* = eta/2 (Markov), Gamma1(r) = kb r + w alpha (r^2 + 4 R r) >= 0 at r = |e|, "
        "z* = (2/eta) E Gamma1";
    j["expected_gamma1"] = m.expected_gamma1;
    j["z_star"] = m.z_star;
    j["markov_bound"] = m.markov_bound;
    j["r_threshold"] = {{"lo", hex(m.r_lo)}, {"hi", hex(m.r_hi)}};
    j["worst_case"] = {{"regime", m.regime}, {"sup_at_r_lo", m.sup_at_r_lo}};
    j["margin"] = m.margin_exact;
    return;
  }
  if (p.attained) {
    const AttainedMarginCertificate& a = *p.attained;
    j["steps"] = a.steps;
    if (a.method == "difference quotient") {
      j["argument"] = "difference-quotient";
      j["multipliers"] = nlohmann::json::array();
      for (const AttainedMarginCertificate::Multiplier& m : a.multipliers)
        j["multipliers"].push_back({{"hypothesis", m.hypothesis}, {"hypothesis_name", m.name}, {"lambda", m.lambda}});
      j["constant"] = a.constant;
    } else {
      j["argument"] = "shrunk-norm";
      j["cases"] = nlohmann::json::array();
      for (const AttainedMarginCertificate::Case& c : a.cases) {
        nlohmann::json k = {{"branch", c.branch}, {"bound", c.bound}};
        if (c.bound == "quadratic") {
          k["lambda"] = c.lambda;
          k["constant"] = c.constant;
        } else {
          k["W"] = c.W;
        }
        j["cases"].push_back(std::move(k));
      }
    }
    j["margin"] = "0";
    return;
  }
  const ExactMultiplierCertificate& mc = *p.multipliers;
  j["inequality"] =
      "violation = sum lambda_i slack_i + A |p_hat|^2 + B identically, lambda_i >= 0, so violation <= max(B, A "
      "rho_max^2 + B) wherever the hypotheses hold";
  j["multipliers"] = nlohmann::json::array();
  for (std::size_t i = 0; i < mc.multipliers.size(); ++i)
    j["multipliers"].push_back({{"hypothesis", mc.multiplier_hypotheses.at(i)},
                                {"hypothesis_name", mc.multipliers[i].first},
                                {"lambda", mc.multipliers[i].second}});
  j["disc_hypothesis"] = mc.disc_hypothesis;
  j["remainder"] = {{"A", mc.A}, {"B", mc.B}};
  j["remainder_max"] = mc.remainder_max;
  j["margin"] = exact_polynomial::text(-exact_polynomial::Q(mc.remainder_max));  // the certified margin: −max
}

}  // namespace

std::string proof_file_name(const CertificateEntry& e) {
  std::string name = e.id;
  if (e.robot == 2) name += ".r2";
  if (e.share) name += fmt::format(".w{}", *e.share);
  return name + ".json";
}

nlohmann::json proof_json(const Certificate& cert, const CertificateEntry& e) {
  nlohmann::json j;
  j["schema"] = kProofSchema;
  j["claim"] = e.id;
  j["robot"] = e.robot;
  j["share"] = e.share ? nlohmann::json(*e.share) : nlohmann::json();
  j["parameter_set"] = {{"name", cert.params.name}, {"file", cert.parameter_file}};
  j["certificate_method"] = e.method;
  if (!e.proof) {
    j["checkable"] = false;
    j["method"] = method_kind(e.method);
    j["reason"] = "this proof method is not exportable yet";
    return j;
  }
  const ClaimProof& p = *e.proof;
  j["checkable"] = true;
  j["method"] = p.kind;
  if (p.assumption || p.markov || p.multipliers || p.attained || !p.lemmas.empty()) {  // not a single tree
    exact_proof_json(j, cert, p);
    return j;
  }
  j["constants"] = constants_json(p);
  j["required_margin"] = rational(p.required_margin);
  j["margin"] = e.margin ? nlohmann::json(rational(*e.margin)) : nlohmann::json();
  nlohmann::json domain = nlohmann::json::array();
  for (std::size_t i = 0; i < p.record.lo.size(); ++i)
    domain.push_back({rational(p.record.lo[i]), rational(p.record.hi[i])});
  j["domain"] = domain;
  if (p.kind != "qp-feasible") j["symmetry"] = std::string(symmetry_name(p.symmetry));
  j["tree"] = tree_json(p.record);
  j["boxes"] = boxes_json(p.record, hypothesis_names(p));
  return j;
}

}  // namespace relsafe::certify
