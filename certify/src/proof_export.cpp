#include "relsafe/certify/proof_export.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "relsafe/certify/sweep.hpp"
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

/// share-lemmas: the other robot's constants that its lemma must carry — those that differ per robot
/// (ParameterSet::condition_params: w and γ; the pair shares the rest, which the file's `constants` record).
nlohmann::json other_robot_json(const ClaimProof& p) {
  if (!p.other_robot) throw std::logic_error("a share-lemmas proof without the other robot's constants");
  return {{"w", rational(p.other_robot->w)}, {"gamma", rational(p.other_robot->gamma)}};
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

nlohmann::json point_json(const Vec2& v) { return nlohmann::json::array({rational(v(0)), rational(v(1))}); }

/// activation.range's closed form r* = 2R + ε + 2sT_s (docs/theory.md, "Activation range") with what it is made
/// of, every number exact: ε = noise + the tags' lever (0 for symmetric pairs, else a rational upper bound on the
/// two shortest arms), s an upper bound on every admissible speed (≥ k_b, or ≥ U_ad's farthest corner).
void activation_json(nlohmann::json& j, const Certificate& cert, const ClaimProof& p, const ActivationRoom& a) {
  using exact_polynomial::Q;
  using exact_polynomial::text;
  const ParameterSet& ps = cert.params;
  const verify::ClaimConstants<double>& k = p.constants;
  auto tags = [](const TagMatrix& t) {
    nlohmann::json out = nlohmann::json::array();
    for (Eigen::Index i = 0; i < t.cols(); ++i) out.push_back(point_json(t.col(i)));
    return out;
  };
  j["inequality"] =
      "r_act >= r* = 2R + eps + 2 s Ts, eps = noise + lever, s^2 >= |v|^2 at every corner v of U_ad (or s >= kb): "
      "|p + tau u| >= rho - tau |u| >= r_act - eps - 2 s Ts >= 2R";
  j["inputs"] = {
      {"R", rational(k.condition.R)},
      {"activation_range", rational(k.activation_range)},
      {"Ts", rational(p.Ts)},
      {"kb", rational(k.condition.kb)},
      {"v_box", nlohmann::json::array({nlohmann::json::array({rational(p.v_box.lo(0)), rational(p.v_box.hi(0))}),
                                       nlohmann::json::array({rational(p.v_box.lo(1)), rational(p.v_box.hi(1))})})},
      {"tags1", tags(ps.tags1)},
      {"tags2", tags(ps.tags2)}};
  // The lever: 0 for two tags per robot symmetric about the centre (verify's activation_range_error), else the
  // sum of the two shortest arms, each bounded above by the smallest double whose square is ≥ the arm's.
  nlohmann::json lever = {{"text", a.lever_text}};
  Q lever_value = 0;
  const bool pairs = ps.tags1.cols() == 2 && ps.tags2.cols() == 2 && ps.tags1.col(0) == -ps.tags1.col(1) &&
                     ps.tags2.col(0) == -ps.tags2.col(1);
  if (a.lever == 0.0 && pairs) {
    lever["argument"] = "symmetric-pairs";
  } else {
    lever["argument"] = "shortest-arms";
    lever["arms"] = nlohmann::json::array();
    for (const TagMatrix* t : {&ps.tags1, &ps.tags2}) {
      Eigen::Index shortest = 0;
      for (Eigen::Index i = 1; i < t->cols(); ++i)
        if (t->col(i).norm() < t->col(shortest).norm()) shortest = i;
      const Vec2 tag = t->col(shortest);
      const Q norm2 = verify::exact_rational(tag(0)) * verify::exact_rational(tag(0)) +
                      verify::exact_rational(tag(1)) * verify::exact_rational(tag(1));
      double bound = tag.norm();
      while (verify::exact_rational(bound) * verify::exact_rational(bound) < norm2)
        bound = std::nextafter(bound, std::numeric_limits<double>::infinity());
      lever["arms"].push_back({{"tag", shortest}, {"bound", rational(bound)}});
      lever_value += verify::exact_rational(bound);
    }
  }
  lever["value"] = text(lever_value);
  const Q eps = verify::exact_rational(a.noise) + lever_value;
  j["range_error"] = {{"noise", rational(a.noise)},
                      {"noise_bounded", a.noise_bounded},
                      {"noise_text", a.noise_text},
                      {"lever", lever},
                      {"total", text(eps)}};
  nlohmann::json corners = nlohmann::json::array();
  for (int c = 0; c < 4; ++c) {
    const Vec2 v(c / 2 == 0 ? p.v_box.lo(0) : p.v_box.hi(0), c % 2 == 0 ? p.v_box.lo(1) : p.v_box.hi(1));
    const Q norm2 = verify::exact_rational(v(0)) * verify::exact_rational(v(0)) +
                    verify::exact_rational(v(1)) * verify::exact_rational(v(1));
    corners.push_back({{"v", point_json(v)}, {"norm2", text(norm2)}});
  }
  j["speed"] = {{"s", rational(k.speed_bound)}, {"corners", corners}};
  const Q s = verify::exact_rational(k.speed_bound), R = verify::exact_rational(k.condition.R);
  const Q Ts = verify::exact_rational(p.Ts), r_act = verify::exact_rational(k.activation_range);
  const Q closest = r_act - eps - Q(2) * s * Ts;
  j["closest_distance"] = text(closest);
  j["smallest_safe"] = text(Q(2) * R + eps + Q(2) * s * Ts);
  j["margin"] = text(closest * closest - Q(4) * R * R);
}

/// An exact proof's data (ClaimProof: assumption, markov, exact-multipliers); every number exact.
void exact_proof_json(nlohmann::json& j, const Certificate& cert, const CertificateEntry& e, const ClaimProof& p,
                      const std::map<std::string, FileDigest>* siblings) {
  if (p.kind == "closed-form") {
    activation_json(j, cert, p, *e.activation);
    return;
  }
  if (!p.lemma_files.empty()) {  // a `.sampled` claim closed by this certificate's `.everywhere` proofs: siblings
    j["constants"] = constants_json(p);
    j["other_robot"] = other_robot_json(p);
    j["inequality"] =
        "each robot's everywhere form p^T v <= w alpha h(p) (another proof file of this directory) with 2 alpha Ts "
        "<= 1, so 2 Ts p^T v <= w h(p); the two lemmas sum to h(p(tau)) >= 0 for tau in [0, Ts]";
    j["lemmas"] = nlohmann::json::array();
    for (const std::string& name : p.lemma_files) {
      FileDigest d;
      if (siblings && siblings->count(name) > 0) {
        d = siblings->at(name);
      } else {  // serialized again to compute its digest (write_proof_files passes the digests of the bytes written)
        const auto sibling = std::find_if(cert.entries.begin(), cert.entries.end(),
                                          [&](const CertificateEntry& o) { return proof_file_name(o) == name; });
        if (sibling == cert.entries.end()) throw std::logic_error("no entry for the sibling proof file " + name);
        d = file_digest(proof_file_text(cert, *sibling));
      }
      j["lemmas"].push_back({{"file", name}, {"bytes", d.bytes}, {"fnv1a64", d.fnv1a64}});
    }
    j["margin"] = "0";
    return;
  }
  if (!p.lemmas.empty()) {  // a `.sampled` claim: each robot's share lemma, with its own proof
    j["constants"] = constants_json(p);
    j["other_robot"] = other_robot_json(p);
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

FileDigest file_digest(const std::string& bytes) { return {bytes.size(), fnv1a64_hex(bytes)}; }

nlohmann::json proof_json(const Certificate& cert, const CertificateEntry& e,
                          const std::map<std::string, FileDigest>* siblings) {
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
  if (p.assumption || p.markov || p.multipliers || p.attained || !p.lemmas.empty() || !p.lemma_files.empty() ||
      p.kind == "closed-form") {  // not a single tree
    exact_proof_json(j, cert, e, p, siblings);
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

std::string proof_file_text(const Certificate& cert, const CertificateEntry& e,
                            const std::map<std::string, FileDigest>* siblings) {
  return proof_json(cert, e, siblings).dump(1) + "\n";
}

void write_proof_files(const Certificate& cert,
                       const std::function<void(const std::string& name, const std::string& bytes)>& write) {
  std::map<std::string, FileDigest> written;
  const auto names_siblings = [](const CertificateEntry& e) { return e.proof && !e.proof->lemma_files.empty(); };
  for (const bool second : {false, true})
    for (const CertificateEntry& e : cert.entries) {
      if (e.status != ProofStatus::proved || names_siblings(e) != second) continue;
      const std::string bytes = proof_file_text(cert, e, &written);
      write(proof_file_name(e), bytes);
      if (!second) written.emplace(proof_file_name(e), file_digest(bytes));
    }
}

}  // namespace relsafe::certify
