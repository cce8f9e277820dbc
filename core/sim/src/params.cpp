#include "relsafe/sim/params.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "params_internal.hpp"
#include "yaml_fields.hpp"

namespace relsafe {
using detail::Field;

ConditionParams<double> ParameterSet::condition_params(int robot) const {
  ConditionParams<double> c{};
  c.R = R;
  c.alpha = alpha;
  c.w = w[robot];
  c.gamma = gamma[robot];
  c.kb = kb;
  c.eta = eta;
  c.M = iss_M;
  c.Mdot = iss_Mdot;
  c.gamma_h = gamma_h;
  c.m1 = m1;
  c.m2 = m2;
  return c;
}

TagLayout ParameterSet::layout_for(int robot) const {
  return robot == 0 ? TagLayout{tags1, tags2} : TagLayout{tags2, tags1};
}

namespace detail {

namespace {
std::array<double, 2> pair_of_positive(const Field& f) {
  const auto v = f.numbers(2);
  for (int i = 0; i < 2; ++i) positive(f.at(i), v[i]);
  return {v[0], v[1]};
}

std::array<double, 2> ordered_interval(const Field& f) {
  const auto v = f.numbers(2);
  if (!(v[0] < v[1])) f.fail(fmt::format("an interval [lo, hi] with lo < hi (got lo = {:g}, hi = {:g})", v[0], v[1]));
  return {v[0], v[1]};
}

TagMatrix read_tags(const Field& f) {
  if (!f.present() || !f.node.IsSequence() || f.node.size() < 1 || f.node.size() > static_cast<std::size_t>(kMaxTags))
    f.fail(fmt::format("a list of 1 to {} tag positions [x, y]", kMaxTags));
  TagMatrix T(2, static_cast<Eigen::Index>(f.node.size()));
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const auto xy = f.at(i).numbers(2);
    T(0, static_cast<Eigen::Index>(i)) = xy[0];
    T(1, static_cast<Eigen::Index>(i)) = xy[1];
    for (std::size_t j = 0; j < i; ++j)
      if (T.col(static_cast<Eigen::Index>(j)) == T.col(static_cast<Eigen::Index>(i)))
        f.at(i).fail(fmt::format("a tag position distinct from tag {}", j));
  }
  return T;
}
}  // namespace

NoiseModel read_noise(const Field& f, const char* scale_key_uniform, const char* scale_key_gaussian) {
  f.require_map();
  const std::string kind = f.child("kind").string();
  if (kind == "none") {
    f.allow_keys({"kind"});
    return NoiseModel::none();
  }
  if (kind == "uniform") {
    f.allow_keys({"kind", scale_key_uniform});
    const Field s = f.child(scale_key_uniform);
    return NoiseModel::uniform(nonnegative(s, s.number()));
  }
  if (kind == "gaussian") {
    f.allow_keys({"kind", scale_key_gaussian});
    const Field s = f.child(scale_key_gaussian);
    return NoiseModel::gaussian(nonnegative(s, s.number()));
  }
  f.child("kind").fail("one of none, uniform, gaussian");
}

ParameterSet parse_parameter_set(const Field& root, const ParameterSetChecks& checks) {
  root.require_map();
  root.allow_keys({"name", "description", "safety", "inputs", "domain", "sensors"});
  ParameterSet ps;
  ps.source = root.source;
  ps.name = root.child("name").present() ? root.child("name").string() : std::string("unnamed");

  const Field s = root.child("safety");
  s.require_map();
  s.allow_keys({"R", "alpha", "w", "gamma", "kb", "eta", "iss", "moments", "gamma_h"});
  ps.R = positive(s.child("R"), s.child("R").number());
  ps.alpha = positive(s.child("alpha"), s.child("alpha").number());
  ps.w = pair_of_positive(s.child("w"));
  for (std::size_t i = 0; i < 2; ++i) ps.w_text[i] = s.child("w").at(i).string();
  if (checks.weights_sum_to_one && std::abs(ps.w[0] + ps.w[1] - 1.0) > 1e-9)
    s.child("w").fail(fmt::format("two positive shares summing to 1 (sum is {:g})", ps.w[0] + ps.w[1]));
  ps.gamma = pair_of_positive(s.child("gamma"));
  ps.kb = positive(s.child("kb"), s.child("kb").number());
  ps.eta = in_open_unit(s.child("eta"), s.child("eta").number_or(0.5));
  if (const Field iss = s.child("iss"); iss.present()) {
    iss.allow_keys({"M", "Mdot"});
    ps.iss_M = nonnegative(iss.child("M"), iss.child("M").number());
    ps.iss_Mdot = iss.child("Mdot").number_or(0.0);
  }
  if (const Field mom = s.child("moments"); mom.present()) {
    mom.allow_keys({"m1", "m2"});
    ps.m1 = nonnegative(mom.child("m1"), mom.child("m1").number());
    ps.m2 = nonnegative(mom.child("m2"), mom.child("m2").number());
    if (ps.m1 * ps.m1 > ps.m2 * (1.0 + 1e-12))
      mom.child("m2").fail(fmt::format("E|e|^2 >= (E|e|)^2 = {:g} (Jensen)", ps.m1 * ps.m1));
  }

  const Field in = root.child("inputs");
  in.require_map();
  in.allow_keys({"v_box", "omega"});
  const Field vb = in.child("v_box");
  if (!vb.present() || !vb.node.IsSequence() || vb.node.size() != 2) vb.fail("[[vx_lo, vx_hi], [vy_lo, vy_hi]]");
  for (int i = 0; i < 2; ++i) {
    const auto iv = ordered_interval(vb.at(static_cast<std::size_t>(i)));
    ps.limits.v.lo(i) = iv[0];
    ps.limits.v.hi(i) = iv[1];
  }
  const auto om = ordered_interval(in.child("omega"));
  ps.limits.omega_lo = om[0];
  ps.limits.omega_hi = om[1];

  const Field dom = root.child("domain");
  dom.require_map();
  dom.allow_keys({"rho_max"});
  ps.rho_max = positive(dom.child("rho_max"), dom.child("rho_max").number());
  if (!(ps.rho_max > 2.0 * ps.R)) dom.child("rho_max").fail(fmt::format("a radius larger than 2R = {:g}", 2 * ps.R));
  ps.gamma_h = s.child("gamma_h").present() ? positive(s.child("gamma_h"), s.child("gamma_h").number())
                                            : 2.0 * ps.rho_max;

  const Field sen = root.child("sensors");
  sen.require_map();
  sen.allow_keys({"tags1", "tags2", "range_noise"});
  ps.tags1 = read_tags(sen.child("tags1"));
  ps.tags2 = read_tags(sen.child("tags2"));
  ps.range_noise = read_noise(sen.child("range_noise"), "half_width", "sigma");
  return ps;
}

YAML::Node load_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the file for reading");
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_yaml_text(buf.str(), path);
}

YAML::Node parse_yaml_text(const std::string& text, const std::string& source) {
  try {
    YAML::Node n = YAML::Load(text);
    if (!n.IsMap()) throw InputError(source, "", "expected a YAML mapping at the top level");
    return n;
  } catch (const YAML::ParserException& e) {
    throw InputError(source, "", fmt::format("not valid YAML (line {}, column {}): {}", e.mark.line + 1,
                                             e.mark.column + 1, e.msg));
  }
}

void apply_override(YAML::Node root, const std::string& assignment, const std::string& what) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(what, assignment, "expected an override of the form dotted.key=value");
  const std::string key = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::ParserException& e) {
    throw InputError(what, key, "expected a YAML value after '=': " + e.msg);
  }
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  YAML::Node node = root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (parts[i].empty()) throw InputError(what, key, "expected a dotted key without empty parts");
    if (!node[parts[i]].IsMap()) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
    YAML::Node next = node[parts[i]];
    node.reset(next);  // rebind (operator= would overwrite the node's content)
  }
  node[parts.back()] = value;
}

}  // namespace detail

ParameterSet parse_parameter_set(const std::string& yaml_text, const std::string& source) {
  return detail::parse_parameter_set(Field{detail::parse_yaml_text(yaml_text, source), source, ""});
}

ParameterSet load_parameter_set(const std::string& path, const std::vector<std::string>& overrides,
                                const ParameterSetChecks& checks) {
  YAML::Node root = detail::load_yaml_file(path);
  std::string source = path;
  for (const auto& o : overrides) detail::apply_override(root, o, path + " (--set)");
  if (!overrides.empty()) source += " (with --set overrides)";
  return detail::parse_parameter_set(Field{root, source, ""}, checks);
}

}  // namespace relsafe
