#include "relsafe/sim/params.hpp"

#include <fmt/format.h>

#include <cmath>
#include <algorithm>
#include <functional>
#include <string_view>

#include "params_internal.hpp"
#include "relsafe/sim/input_text.hpp"
#include "relsafe/sim/parameter_schema.hpp"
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

/// The field of a dotted key below `root` ("safety.iss.M").
/// (Recursive: assigning a Field would assign through its YAML::Node into the tree.)
Field field_at(const Field& root, std::string_view dotted) {
  const std::size_t dot = dotted.find('.');
  if (dot == std::string_view::npos) return root.child(std::string(dotted));
  return field_at(root.child(std::string(dotted.substr(0, dot))), dotted.substr(dot + 1));
}

/// The dotted path of the mapping that holds `key` ("" for a top-level key).
std::string_view group_of(std::string_view key) {
  const auto dot = key.rfind('.');
  return dot == std::string_view::npos ? std::string_view() : key.substr(0, dot);
}

/// The keys a mapping of the schema may hold, in table order (the next part of every key below `group`).
std::vector<std::string> keys_of_group(std::string_view group) {
  std::vector<std::string> out;
  for (const ParameterKey& k : parameter_schema()) {
    if (!group.empty() &&
        (k.key.size() <= group.size() || k.key.substr(0, group.size()) != group || k.key[group.size()] != '.'))
      continue;
    const std::string_view rest = group.empty() ? k.key : k.key.substr(group.size() + 1);
    const std::string part(rest.substr(0, rest.find('.')));
    if (std::find(out.begin(), out.end(), part) == out.end()) out.push_back(part);
  }
  return out;
}

double in_range(const Field& f, double x, const ParameterRange& r) {
  if (!r.contains(x)) f.fail(describe_range(r));
  return x;
}

void read_interval(const Field& f, const ParameterRange& r, std::vector<double>& out) {
  const auto v = f.numbers(2);
  for (std::size_t i = 0; i < 2; ++i) in_range(f.at(i), v[i], r);
  if (!(v[0] < v[1])) f.fail(fmt::format("an interval [lo, hi] with lo < hi (got lo = {:g}, hi = {:g})", v[0], v[1]));
  out.insert(out.end(), v.begin(), v.end());
}

void read_tags(const Field& f, const ParameterRange& r, std::vector<double>& out) {
  if (!f.present() || !f.node.IsSequence() || f.node.size() < 1 || f.node.size() > static_cast<std::size_t>(kMaxTags))
    f.fail(fmt::format("a list of 1 to {} tag positions [x, y]", kMaxTags));
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const auto xy = f.at(i).numbers(2);
    for (std::size_t c = 0; c < 2; ++c) in_range(f.at(i).at(c), xy[c], r);
    for (std::size_t j = 0; j < i; ++j)
      if (out[2 * j] == xy[0] && out[2 * j + 1] == xy[1])
        f.at(i).fail(fmt::format("a tag position distinct from tag {}", j));
    out.insert(out.end(), xy.begin(), xy.end());
  }
}

/// Reads `f` as the schema says for `k`, every number checked against its range.
ParameterValue read_value(const ParameterKey& k, const Field& f) {
  ParameterValue v;
  switch (k.shape) {
    case ParameterShape::text: v.text = f.string(); break;
    case ParameterShape::number: v.numbers = {in_range(f, f.number(), k.range)}; break;
    case ParameterShape::pair:
      v.numbers = f.numbers(2);
      for (std::size_t i = 0; i < 2; ++i) in_range(f.at(i), v.numbers[i], k.range);
      break;
    case ParameterShape::interval: read_interval(f, k.range, v.numbers); break;
    case ParameterShape::box:
      if (!f.present() || !f.node.IsSequence() || f.node.size() != 2) f.fail("[[vx_lo, vx_hi], [vy_lo, vy_hi]]");
      for (std::size_t i = 0; i < 2; ++i) read_interval(f.at(i), k.range, v.numbers);
      break;
    case ParameterShape::tags: read_tags(f, k.range, v.numbers); break;
    case ParameterShape::noise: {
      const NoiseModel n = read_noise(f, "half_width", "sigma", k.range.hi);
      v.text = n.kind == NoiseModel::Kind::uniform    ? "uniform"
               : n.kind == NoiseModel::Kind::gaussian ? "gaussian"
                                                      : "none";
      if (n.kind != NoiseModel::Kind::none) v.numbers = {n.scale};
      break;
    }
  }
  return v;
}

}  // namespace

TagMatrix read_tag_matrix(const Field& f) {
  const ParameterValue v = read_value(*find_parameter_key("sensors.tags1"), f);
  TagMatrix T(2, static_cast<Eigen::Index>(v.numbers.size() / 2));
  for (Eigen::Index i = 0; i < T.cols(); ++i)
    T.col(i) = Vec2(v.numbers[static_cast<std::size_t>(2 * i)], v.numbers[static_cast<std::size_t>(2 * i + 1)]);
  return T;
}

NoiseModel read_noise(const Field& f, const char* scale_key_uniform, const char* scale_key_gaussian, double max_scale) {
  f.require_map();
  const std::string kind = f.child("kind").string();
  auto scale = [&](const char* key) {
    const Field s = f.child(key);
    const double x = nonnegative(s, s.number());
    if (x > max_scale) s.fail(fmt::format("a number >= 0 and <= {:g}", max_scale));
    return x;
  };
  if (kind == "none") {
    f.allow_keys({"kind"});
    return NoiseModel::none();
  }
  if (kind == "uniform") {
    f.allow_keys({"kind", scale_key_uniform});
    return NoiseModel::uniform(scale(scale_key_uniform));
  }
  if (kind == "gaussian") {
    f.allow_keys({"kind", scale_key_gaussian});
    return NoiseModel::gaussian(scale(scale_key_gaussian));
  }
  f.child("kind").fail("one of none, uniform, gaussian");
}

ParameterSet parse_parameter_set(const Field& root, const ParameterSetChecks& checks) {
  root.require_map();
  ParameterSet ps;
  ps.source = root.source;
  // Every mapping of the schema is checked before its first key is read: required when it holds a required
  // key, and holding only the schema's keys.
  std::vector<std::string> checked;
  std::function<void(const std::string&)> check_group = [&](const std::string& g) {
    if (std::find(checked.begin(), checked.end(), g) != checked.end()) return;
    if (!g.empty()) check_group(std::string(group_of(g)));
    const Field f = g.empty() ? root : field_at(root, g);
    bool required = g.empty();
    for (const ParameterKey& k : parameter_schema())
      required = required || (group_of(k.key) == g && k.presence == ParameterPresence::required);
    if (required || f.present()) f.require_map();
    f.allow_keys(keys_of_group(g));
    checked.push_back(g);
  };
  for (const ParameterKey& k : parameter_schema()) {
    const std::string g(group_of(k.key));
    check_group(g);
    const Field f = field_at(root, k.key);
    const bool needed = k.presence == ParameterPresence::required ||
                        (k.presence == ParameterPresence::with_group && field_at(root, g).present());
    if (f.present() || needed) k.set(ps, read_value(k, f));
  }
  if (!root.child("name").present()) ps.name = "unnamed";

  // Conditions across keys (the schema's `constraint` column).
  const Field s = root.child("safety");
  for (std::size_t i = 0; i < 2; ++i) ps.w_text[i] = s.child("w").at(i).string();
  if (checks.weights_sum_to_one && std::abs(ps.w[0] + ps.w[1] - 1.0) > 1e-9)
    s.child("w").fail(fmt::format("two positive shares summing to 1 (sum is {:g})", ps.w[0] + ps.w[1]));
  if (ps.m1 * ps.m1 > ps.m2 * (1.0 + 1e-12))
    field_at(root, "safety.moments.m2").fail(fmt::format("E|e|^2 >= (E|e|)^2 = {:g} (Jensen)", ps.m1 * ps.m1));
  const Field rho = field_at(root, "domain.rho_max");
  if (!(ps.rho_max > 2.0 * ps.R)) rho.fail(fmt::format("a radius larger than 2R = {:g}", 2 * ps.R));
  if (!s.child("gamma_h").present()) ps.gamma_h = 2.0 * ps.rho_max;
  check_derived_magnitudes(ps);
  return ps;
}

YAML::Node load_yaml_file(const std::string& path, std::string_view what) {
  return parse_yaml_text(read_input_file(path, what), path);
}

YAML::Node parse_yaml_text(const std::string& text, const std::string& source) {
  require_strict_yaml(text, source);
  try {
    YAML::Node n = YAML::Load(text);
    if (!n.IsMap()) throw InputError(source, "", "expected a YAML mapping at the top level");
    return n;
  } catch (const YAML::ParserException& e) {
    throw InputError(source, "",
                     fmt::format("not valid YAML (line {}, column {}): {}", e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

void apply_override(YAML::Node root, const std::string& assignment, const std::string& what) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(what, assignment, "expected an override of the form dotted.key=value");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (text.find_first_not_of(" \t") == std::string::npos)
    throw InputError(what, key, "expected a YAML value after '=', got nothing (an empty value would reset the key)");
  require_strict_yaml(text, what + " " + key);
  YAML::Node value;
  try {
    value = YAML::Load(text);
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
  for (const auto& part : parts)
    if (part.empty()) throw InputError(what, key, "expected a dotted key without empty parts");
  YAML::Node node = root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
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
  YAML::Node root = detail::load_yaml_file(path, "parameter set");
  std::string source = path;
  for (const auto& o : overrides) detail::apply_override(root, o, path + " (--set)");
  if (!overrides.empty()) source += " (with --set overrides)";
  return detail::parse_parameter_set(Field{root, source, ""}, checks);
}

}  // namespace relsafe
