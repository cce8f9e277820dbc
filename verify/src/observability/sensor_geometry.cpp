// Layout files and the layout comparison (sensor_geometry.hpp).
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "observability_kernel.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/input_text.hpp"
#include "relsafe/sim/parameter_schema.hpp"
#include "relsafe/verify/sensor_geometry.hpp"

namespace relsafe::verify {

double information_objective(const RelState& x, const TagLayout& layout, double range_variance) {
  return detail::gram_spectrum(relative_range_jacobian(x, layout), range_variance).lambda_min();
}

namespace {

constexpr std::size_t kMaxLayoutsPerFile = 16;
/// Tag coordinates: the range of a parameter set's sensors.tags1.
const ParameterRange kTagRange = find_parameter_key("sensors.tags1")->range;

struct Node {  // a YAML node and its key path, for messages
  YAML::Node node;
  const std::string& source;
  std::string path;
  [[noreturn]] void fail(const std::string& expected) const { throw InputError(source, path, "expected " + expected); }
  Node child(const std::string& k) const {
    return {node.IsMap() ? node[k] : YAML::Node(YAML::NodeType::Undefined), source, path.empty() ? k : path + "." + k};
  }
  Node at(std::size_t i) const { return {node[i], source, path + "[" + std::to_string(i) + "]"}; }
  bool present() const { return node.IsDefined() && !node.IsNull(); }
  void allow_keys(std::initializer_list<const char*> keys) const {
    for (const auto& kv : node) {
      const std::string k = kv.first.as<std::string>();
      bool ok = false;
      for (const char* a : keys) ok = ok || k == a;
      if (!ok) {
        std::string list;
        for (const char* a : keys) list += (list.empty() ? "" : ", ") + std::string(a);
        throw InputError(source, path.empty() ? k : path + "." + k,
                         "expected one of the keys " + list + " (unknown key)");
      }
    }
  }
  std::string string() const {
    if (!present() || !node.IsScalar()) fail("a string");
    return node.as<std::string>();
  }
  double number() const {
    if (!present() || !node.IsScalar()) fail("a number");
    try {
      const double v = node.as<double>();
      if (!std::isfinite(v)) fail("a finite number");
      return v;
    } catch (const YAML::BadConversion&) {
      fail("a number, got '" + node.as<std::string>() + "'");
    }
  }
};

TagMatrix read_tags(const Node& f) {
  if (!f.present() || !f.node.IsSequence() || f.node.size() < 1 || f.node.size() > static_cast<std::size_t>(kMaxTags))
    f.fail(fmt::format("a list of 1 to {} tag positions [x, y] in m", kMaxTags));
  TagMatrix T(2, static_cast<Eigen::Index>(f.node.size()));
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const Node t = f.at(i);
    if (!t.node.IsSequence() || t.node.size() != 2) t.fail("a tag position [x, y] (two numbers, m)");
    const auto c = static_cast<Eigen::Index>(i);
    for (Eigen::Index k = 0; k < 2; ++k) {
      const Node xk = t.at(static_cast<std::size_t>(k));
      T(k, c) = xk.number();
      if (!kTagRange.contains(T(k, c))) xk.fail(describe_range(kTagRange) + " (m), got '" + xk.node.Scalar() + "'");
    }
    for (Eigen::Index j = 0; j < c; ++j)
      if (T.col(j) == T.col(c)) t.fail(fmt::format("a tag position distinct from tag {} of the same robot", j));
  }
  return T;
}

}  // namespace

LayoutSet parse_layout_set(const std::string& text, const std::string& source) {
  require_strict_yaml(text, source);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source, "",
                     fmt::format("not valid YAML (line {}, column {}): {}", e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  const Node r{root, source, ""};
  if (!root.IsMap()) r.fail("a YAML mapping with a 'layouts' list at the top level");
  r.allow_keys({"name", "description", "layouts"});
  LayoutSet set;
  set.source = source;
  set.name = r.child("name").present() ? r.child("name").string() : std::string("layouts");
  const Node ls = r.child("layouts");
  if (!ls.present() || !ls.node.IsSequence() || ls.node.size() < 1 || ls.node.size() > kMaxLayoutsPerFile)
    ls.fail(fmt::format("a list of 1 to {} layouts, each with name, tags1 and (optionally) tags2", kMaxLayoutsPerFile));
  std::set<std::string> names;
  for (std::size_t i = 0; i < ls.node.size(); ++i) {
    const Node l = ls.at(i);
    if (!l.node.IsMap()) l.fail("a mapping with keys name, description, tags1, tags2");
    l.allow_keys({"name", "description", "tags1", "tags2"});
    NamedLayout nl;
    nl.name = l.child("name").string();
    if (nl.name.empty()) l.child("name").fail("a non-empty name");
    if (!names.insert(nl.name).second) l.child("name").fail("a name not used by another layout of the file");
    if (l.child("description").present()) nl.description = l.child("description").string();
    nl.layout.self = read_tags(l.child("tags1"));
    nl.layout.other = l.child("tags2").present() ? read_tags(l.child("tags2")) : nl.layout.self;
    set.layouts.push_back(std::move(nl));
  }
  return set;
}

LayoutSet load_layout_set(const std::string& path) {
  return parse_layout_set(read_input_file(path, "layout file"), path);
}

std::vector<LayoutScore> compare_layouts(const LayoutSet& set, double range_variance,
                                         const LayoutComparisonOptions& opt, std::vector<ObservabilityMap>* maps) {
  std::vector<LayoutScore> out;
  if (maps) maps->clear();
  for (const NamedLayout& nl : set.layouts) {
    LayoutScore sc;
    sc.layout = nl;
    sc.structural = layout_degeneracy(nl.layout);
    ObservabilityMap m = compute_observability_map(nl.layout, range_variance, opt.grid, opt.map);
    sc.stats = map_statistics(m, opt.r_min, opt.r_max);
    GeometrySearchOptions so = opt.search;
    so.search_layout = false;
    so.r_min = opt.r_min;
    so.r_max = opt.r_max;
    so.keep = 1;
    // The map's worst cells in the region start the search (then the seeded random starts).
    {
      std::vector<std::size_t> cells;
      const std::size_t nx = static_cast<std::size_t>(m.grid.x.n), ny = static_cast<std::size_t>(m.grid.y.n);
      for (std::size_t k = 0; k < m.lambda1.size(); ++k) {
        const double r =
            std::hypot(m.grid.x.at(static_cast<int>(k % nx)), m.grid.y.at(static_cast<int>((k / nx) % ny)));
        if (r >= opt.r_min && r <= opt.r_max) cells.push_back(k);
      }
      const std::size_t n_seed = std::min<std::size_t>(cells.size(), 8);
      std::partial_sort(cells.begin(), cells.begin() + static_cast<std::ptrdiff_t>(n_seed), cells.end(),
                        [&](std::size_t a, std::size_t b) {
                          return m.lambda1[a] < m.lambda1[b] || (m.lambda1[a] == m.lambda1[b] && a < b);
                        });
      so.initial_poses.clear();
      for (std::size_t i = 0; i < n_seed; ++i) so.initial_poses.push_back(m.pose(cells[i]));
    }
    const GeometrySearchResult sr = search_sensor_geometry(nl.layout, range_variance, so);
    if (!sr.best.empty()) sc.adversarial = sr.best.front();
    sc.search_stopped_by = sr.stopped_by;
    out.push_back(std::move(sc));
    if (maps) maps->push_back(std::move(m));
  }
  return out;
}

}  // namespace relsafe::verify
