// A sweep spec: YAML → SweepSpec, every refusal an InputError naming the spec file and the key
// (docs/sweep.md, "Spec"). Axis values are validated by the base file's own loader, once per value.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "relsafe/certify/certificate.hpp"
#include "relsafe/certify/sweep.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/input_text.hpp"
#include "relsafe/sim/parameter_schema.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/verify/claims.hpp"
#include "sweep_internal.hpp"

namespace fs = std::filesystem;

namespace relsafe::certify {
namespace {

/// The groups of a parameter-set file: a key outside them belongs to a scenario (or to nothing).
constexpr const char* kParameterGroups[] = {"name", "description", "safety", "inputs", "domain", "sensors"};
/// Halton's bases: the first primes, one per sampled key.
constexpr int kHaltonPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53};

class SpecReader {
 public:
  explicit SpecReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const {
    throw InputError(file_, key, expected);
  }

  void only_keys(const YAML::Node& map, const std::string& where, std::initializer_list<const char*> allowed) const {
    if (!map.IsMap()) fail(where, "expected a mapping");
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return k == a; }))
        fail(join(where, k), fmt::format("unknown key (expected one of: {})", fmt::join(allowed, ", ")));
    }
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "expected a number");
    double x = 0.0;
    try {
      x = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, fmt::format("expected a number, got '{}'", n.Scalar()));
    }
    if (!std::isfinite(x)) fail(key, "expected a finite number");
    return x;
  }

  long long integer(const YAML::Node& n, const std::string& key, long long lo, long long hi) const {
    const double x = number(n, key);
    if (x != std::floor(x) || x < static_cast<double>(lo) || x > static_cast<double>(hi))
      fail(key, fmt::format("expected an integer from {} to {}, got {}", lo, hi, n.Scalar()));
    return static_cast<long long>(x);
  }

  std::uint64_t seed(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "expected a seed (an integer >= 0)");
    try {
      const std::string& s = n.Scalar();
      if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) throw YAML::Exception({}, "");
      return n.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      fail(key, fmt::format("expected a seed (an integer from 0 to 2^64 - 1), got '{}'", n.Scalar()));
    }
  }

  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar() || n.Scalar().empty()) fail(key, "expected a non-empty string");
    return n.Scalar();
  }

  bool boolean(const YAML::Node& n, const std::string& key) const {
    try {
      if (n.IsScalar()) return n.as<bool>();
    } catch (const YAML::Exception&) {
    }
    fail(key, "expected true or false");
  }

  static std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

std::vector<double> expand_range(const SpecReader& r, const YAML::Node& n, const std::string& key, bool logarithmic) {
  if (!n.IsSequence() || n.size() != 3) r.fail(key, "expected [a, b, n]");
  const double a = r.number(n[0], key), b = r.number(n[1], key);
  const long long count = r.integer(n[2], key, 1, kMaxForcedSweepCells);
  if (logarithmic && !(a > 0.0 && b > 0.0))
    r.fail(key, fmt::format("expected bounds > 0 for a logspace, got [{}, {}]", a, b));
  std::vector<double> v;
  for (long long k = 0; k < count; ++k) {
    const double t = count == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(count - 1);
    double x = logarithmic ? a * std::pow(b / a, t) : a + (b - a) * t;
    if (k == count - 1 && count > 1) x = b;  // the end exactly as written
    if (k == 0) x = a;
    v.push_back(x);
  }
  return v;
}

SweepAxis read_axis(const SpecReader& r, const YAML::Node& n, const std::string& where) {
  r.only_keys(n, where, {"key", "values", "linspace", "logspace"});
  SweepAxis axis;
  if (!n["key"]) r.fail(where, "expected 'key: dotted.key'");
  axis.key = r.text(n["key"], where + ".key");
  int forms = 0;
  for (const char* kind : {"values", "linspace", "logspace"})
    if (n[kind]) {
      ++forms;
      axis.kind = kind;
    }
  if (forms != 1) r.fail(axis.key, "expected exactly one of values: [..], linspace: [a, b, n], logspace: [a, b, n]");
  const std::string key = axis.key + " (" + axis.kind + ")";
  if (axis.kind == "values") {
    const YAML::Node vals = n["values"];
    if (!vals.IsSequence() || vals.size() == 0) r.fail(key, "expected a non-empty list of numbers");
    for (const auto& v : vals) axis.values.push_back(r.number(v, key));
  } else {
    axis.values = expand_range(r, n[axis.kind], key, axis.kind == "logspace");
  }
  return axis;
}

bool is_parameter_key_path(const std::string& key) {
  const std::string group = key.substr(0, key.find('.'));
  return std::any_of(std::begin(kParameterGroups), std::end(kParameterGroups),
                     [&](const char* g) { return group == g; });
}

/// Checks that `key` can be swept on the base; for a pair key (one number per robot) sets `pair`.
void check_key(const SpecReader& r, const SweepSpec& spec, const std::string& key, bool& pair) {
  const std::string param_key =
      spec.base_is_scenario ? (key.rfind("params.", 0) == 0 ? key.substr(7) : std::string()) : key;
  pair = false;
  if (!spec.base_is_scenario && !is_parameter_key_path(key))
    r.fail(key,
           fmt::format(
               "is not a parameter-set key, and the base {} is a parameter set (a scenario key needs a scenario base)",
               spec.base));
  if (param_key.empty()) return;  // a scenario key: its loader decides
  const ParameterKey* k = find_parameter_key(param_key);
  if (k == nullptr) r.fail(key, fmt::format("the base {} has no such key (the keys: docs/parameters.md)", spec.base));
  if (k->shape != ParameterShape::number && k->shape != ParameterShape::pair)
    r.fail(key, fmt::format("expected a key of one number or a pair (one number per robot), not a {}",
                            parameter_shape_name(k->shape)));
  pair = k->shape == ParameterShape::pair;
}

}  // namespace

namespace detail {

std::string override_text(const std::string& key, double value, bool pair) {
  return pair ? fmt::format("{}=[{}, {}]", key, value, value) : fmt::format("{}={}", key, value);
}

ParameterSet load_cell_parameters(const SweepSpec& spec, const std::vector<std::string>& overrides,
                                  std::optional<Scenario>* scenario) {
  if (spec.base_is_scenario) {
    ScenarioLoadOptions o;
    o.overrides = overrides;
    o.only_variant = spec.variant;
    Scenario sc = load_scenario(spec.base_path, o).front();
    ParameterSet ps = sc.params;
    if (scenario != nullptr) *scenario = std::move(sc);
    return ps;
  }
  return load_parameter_set(spec.base_path, overrides, ParameterSetChecks{.weights_sum_to_one = false});
}

}  // namespace detail

SweepSpec load_sweep_spec(const std::string& path, bool force) {
  const SpecReader r(path);
  const std::string text = read_input_file(path, "sweep spec");
  require_strict_yaml(text, path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    r.fail("", "expected a YAML sweep spec: " + e.msg);
  }
  r.only_keys(root, "", {"name", "base", "variant", "axes", "sample", "compute"});

  SweepSpec spec;
  spec.spec_file = path;
  if (root["name"]) spec.name = r.text(root["name"], "name");
  if (!root["base"]) r.fail("base", "expected the base parameter set or scenario (a path relative to the spec)");
  spec.base = r.text(root["base"], "base");
  const fs::path base_path =
      fs::path(spec.base).is_absolute() ? fs::path(spec.base) : fs::path(path).parent_path() / spec.base;
  spec.base_path = base_path.lexically_normal().string();
  const std::string base_text = read_input_file(spec.base_path, "parameter set or scenario (the sweep's base)");
  spec.base_is_scenario = verify::is_scenario_text(base_text);
  if (root["variant"]) {
    if (!spec.base_is_scenario) r.fail("variant", fmt::format("a parameter-set base ({}) has no variants", spec.base));
    spec.variant = r.text(root["variant"], "variant");
  }
  // The base itself must load (its own errors name its file); a scenario with variants needs `variant:`.
  if (spec.base_is_scenario) {
    ScenarioLoadOptions o;
    o.only_variant = spec.variant;
    const auto variants = load_scenario(spec.base_path, o);
    if (variants.size() > 1)
      r.fail("variant", fmt::format("the scenario {} has {} variants: name one", spec.base, variants.size()));
  } else {
    detail::load_cell_parameters(spec, {}, nullptr);
  }

  // axes or sample
  if (root["axes"] && root["sample"]) r.fail("sample", "expected either axes: or sample:, not both");
  if (!root["axes"] && !root["sample"])
    r.fail("axes", "expected axes: [{key: .., values: [..]}, ...] or a sample: block");
  long double cells = 1;
  if (root["axes"]) {
    const YAML::Node axes = root["axes"];
    if (!axes.IsSequence() || axes.size() == 0) r.fail("axes", "expected a non-empty list of axes");
    std::set<std::string> seen;
    for (std::size_t i = 0; i < axes.size(); ++i) {
      SweepAxis a = read_axis(r, axes[i], fmt::format("axes[{}]", i));
      if (!seen.insert(a.key).second) r.fail(a.key, "is swept by two axes");
      cells *= static_cast<long double>(a.values.size());
      spec.axes.push_back(std::move(a));
    }
  } else {
    const YAML::Node s = root["sample"];
    r.only_keys(s, "sample", {"method", "count", "seed", "box"});
    SweepSample sample;
    if (s["method"]) sample.method = r.text(s["method"], "sample.method");
    if (sample.method == "sobol")
      r.fail("sample.method",
             "sobol is not available: use halton (a Halton sequence with a Cranley-Patterson rotation; docs/sweep.md)");
    if (sample.method != "halton") r.fail("sample.method", fmt::format("expected halton, got '{}'", sample.method));
    if (!s["count"]) r.fail("sample.count", "expected the number of points");
    sample.count = r.integer(s["count"], "sample.count", 1, kMaxForcedSweepCells);
    if (s["seed"]) sample.seed = r.seed(s["seed"], "sample.seed");
    const YAML::Node box = s["box"];
    if (!box || !box.IsMap() || box.size() == 0) r.fail("sample.box", "expected {dotted.key: [lo, hi], ...}");
    if (box.size() > std::size(kHaltonPrimes))
      r.fail("sample.box", fmt::format("expected at most {} keys", std::size(kHaltonPrimes)));
    for (const auto& kv : box) {
      const std::string key = kv.first.as<std::string>();
      if (!kv.second.IsSequence() || kv.second.size() != 2) r.fail(key, "expected [lo, hi]");
      const double lo = r.number(kv.second[0], key), hi = r.number(kv.second[1], key);
      if (!(lo < hi)) r.fail(key, fmt::format("expected lo < hi, got [{}, {}]", lo, hi));
      sample.keys.push_back(key);
      sample.box.emplace_back(lo, hi);
    }
    Rng rng(sample.seed);
    for (std::size_t d = 0; d < sample.keys.size(); ++d)
      sample.shift.push_back(sample.seed == 0 ? 0.0 : rng.uniform01());
    cells = static_cast<long double>(sample.count);
    spec.sample = std::move(sample);
  }
  const long long limit = force ? kMaxForcedSweepCells : kMaxSweepCells;
  if (cells > static_cast<long double>(limit))
    r.fail(root["axes"] ? "axes" : "sample.count", fmt::format("{:.0Lf} cells is over the limit of {}{}", cells, limit,
                                                               force ? "" : " (pass --force to run more)"));

  // compute
  const std::vector<std::string> all = certificate_claim_ids();
  for (const auto& id : all)
    if (id.size() > 9 && id.compare(id.size() - 9, 9, ".boundary") == 0) spec.claims.push_back(id);
  if (root["compute"]) {
    const YAML::Node c = root["compute"];
    r.only_keys(c, "compute", {"claims", "feasibility", "max_boxes", "search_budget", "seed", "monte_carlo"});
    if (c["claims"]) {
      if (!c["claims"].IsSequence()) r.fail("compute.claims", "expected a list of claim ids");
      spec.claims.clear();
      for (const auto& n : c["claims"]) {
        const std::string id = r.text(n, "compute.claims");
        if (std::find(all.begin(), all.end(), id) == all.end())
          r.fail("compute.claims", fmt::format("unknown claim '{}' (expected ids from: {})", id, fmt::join(all, ", ")));
        if (std::find(spec.claims.begin(), spec.claims.end(), id) == spec.claims.end()) spec.claims.push_back(id);
      }
    }
    if (c["feasibility"]) spec.feasibility = r.boolean(c["feasibility"], "compute.feasibility");
    if (c["max_boxes"])
      spec.max_boxes = static_cast<long>(r.integer(c["max_boxes"], "compute.max_boxes", 1000, 4'000'000'000L));
    if (c["search_budget"])
      spec.search_budget = static_cast<long>(r.integer(c["search_budget"], "compute.search_budget", 100, 100'000'000));
    if (c["seed"]) spec.seed = r.seed(c["seed"], "compute.seed");
    if (c["monte_carlo"]) {
      const YAML::Node m = c["monte_carlo"];
      r.only_keys(m, "compute.monte_carlo", {"runs", "seed", "confidence", "interval"});
      if (!spec.base_is_scenario)
        r.fail("compute.monte_carlo",
               fmt::format("a Monte Carlo campaign needs a scenario base; {} is a parameter set", spec.base));
      SweepMonteCarlo mc;
      if (!m["runs"]) r.fail("compute.monte_carlo.runs", "expected the number of runs per cell");
      mc.runs = static_cast<int>(r.integer(m["runs"], "compute.monte_carlo.runs", 1, 10'000'000));
      if (m["seed"]) mc.seed = r.seed(m["seed"], "compute.monte_carlo.seed");
      if (m["confidence"]) {
        mc.confidence = r.number(m["confidence"], "compute.monte_carlo.confidence");
        if (!(mc.confidence > 0.0 && mc.confidence < 1.0))
          r.fail("compute.monte_carlo.confidence", "expected a number in (0, 1)");
      }
      if (m["interval"]) {
        const std::string i = r.text(m["interval"], "compute.monte_carlo.interval");
        if (i == "wilson") mc.interval = BinomialIntervalMethod::wilson;
        else if (i != "clopper-pearson")
          r.fail("compute.monte_carlo.interval", fmt::format("expected clopper-pearson or wilson, got '{}'", i));
      }
      spec.monte_carlo = mc;
    }
  }
  if (spec.claims.empty() && !spec.feasibility && !spec.monte_carlo)
    r.fail("compute", "expected something to compute (claims, feasibility or monte_carlo)");

  // every swept value through the base file's loader, one at a time
  const auto try_value = [&](const std::string& key, double value, bool pair) {
    try {
      detail::load_cell_parameters(spec, {detail::override_text(key, value, pair)}, nullptr);
    } catch (const InputError& e) {
      r.fail(key, fmt::format("the base {} refuses the value {}: {}", spec.base, value, e.expected()));
    }
  };
  for (auto& a : spec.axes) {
    bool pair = false;
    check_key(r, spec, a.key, pair);
    for (double v : a.values) try_value(a.key, v, pair);
  }
  if (spec.sample)
    for (std::size_t d = 0; d < spec.sample->keys.size(); ++d) {
      bool pair = false;
      check_key(r, spec, spec.sample->keys[d], pair);
      try_value(spec.sample->keys[d], spec.sample->box[d].first, pair);
      try_value(spec.sample->keys[d], spec.sample->box[d].second, pair);
    }

  spec.hash = fnv1a64_hex(sweep_spec_json(spec).dump() + "\n" + base_text);
  return spec;
}

std::vector<std::string> sweep_keys(const SweepSpec& spec) {
  if (spec.sample) return spec.sample->keys;
  std::vector<std::string> keys;
  for (const auto& a : spec.axes) keys.push_back(a.key);
  return keys;
}

long long sweep_cell_count(const SweepSpec& spec) {
  if (spec.sample) return spec.sample->count;
  long long n = 1;
  for (const auto& a : spec.axes) n *= static_cast<long long>(a.values.size());
  return n;
}

std::vector<double> sweep_cell_values(const SweepSpec& spec, long long index) {
  std::vector<double> v;
  if (spec.sample) {
    const SweepSample& s = *spec.sample;
    for (std::size_t d = 0; d < s.keys.size(); ++d) {
      // radical inverse of index + 1 in base p (index 0 would be the box's corner)
      const long long p = kHaltonPrimes[d];
      double u = 0.0, f = 1.0 / static_cast<double>(p);
      for (long long n = index + 1; n > 0; n /= p, f /= static_cast<double>(p)) u += f * static_cast<double>(n % p);
      u += s.shift[d];
      if (u >= 1.0) u -= 1.0;
      v.push_back(s.box[d].first + (s.box[d].second - s.box[d].first) * u);
    }
    return v;
  }
  // mixed radix, the last axis fastest
  v.resize(spec.axes.size());
  long long rest = index;
  for (std::size_t k = spec.axes.size(); k-- > 0;) {
    const auto n = static_cast<long long>(spec.axes[k].values.size());
    v[k] = spec.axes[k].values[static_cast<std::size_t>(rest % n)];
    rest /= n;
  }
  return v;
}

std::vector<std::string> sweep_cell_overrides(const SweepSpec& spec, long long index) {
  const std::vector<std::string> keys = sweep_keys(spec);
  const std::vector<double> values = sweep_cell_values(spec, index);
  std::vector<std::string> out;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const std::string param_key =
        spec.base_is_scenario ? (keys[k].rfind("params.", 0) == 0 ? keys[k].substr(7) : std::string()) : keys[k];
    const ParameterKey* pk = param_key.empty() ? nullptr : find_parameter_key(param_key);
    out.push_back(detail::override_text(keys[k], values[k], pk != nullptr && pk->shape == ParameterShape::pair));
  }
  return out;
}

nlohmann::json sweep_spec_json(const SweepSpec& spec) {
  nlohmann::json j;
  j["name"] = spec.name;
  j["base"] = spec.base;
  j["base_kind"] = spec.base_is_scenario ? "scenario" : "parameter set";
  if (!spec.variant.empty()) j["variant"] = spec.variant;
  if (spec.sample) {
    const SweepSample& s = *spec.sample;
    nlohmann::json box = nlohmann::json::array();
    for (std::size_t d = 0; d < s.keys.size(); ++d)
      box.push_back({{"key", s.keys[d]},
                     {"lo", s.box[d].first},
                     {"hi", s.box[d].second},
                     {"prime", kHaltonPrimes[d]},
                     {"shift", s.shift[d]}});
    j["sample"] = {{"method", s.method},
                   {"count", s.count},
                   {"seed", s.seed},
                   {"scrambling", s.seed == 0 ? "none" : "Cranley-Patterson rotation drawn from the seed"},
                   {"box", box}};
  } else {
    nlohmann::json axes = nlohmann::json::array();
    for (const auto& a : spec.axes) axes.push_back({{"key", a.key}, {"kind", a.kind}, {"values", a.values}});
    j["axes"] = axes;
  }
  j["cells"] = sweep_cell_count(spec);
  nlohmann::json c;
  c["claims"] = spec.claims;
  c["feasibility"] = spec.feasibility;
  c["max_boxes"] = spec.max_boxes;
  c["search_budget"] = spec.search_budget;
  c["seed"] = spec.seed;
  if (spec.monte_carlo) {
    const SweepMonteCarlo& m = *spec.monte_carlo;
    c["monte_carlo"] = {{"runs", m.runs},
                        {"seed", m.seed},
                        {"confidence", m.confidence},
                        {"interval", m.interval == BinomialIntervalMethod::wilson ? "wilson" : "clopper-pearson"}};
  }
  j["compute"] = c;
  j["seed_rule"] = "cell i: certificate seed run_seed(compute.seed, i), Monte Carlo seed run_seed(monte_carlo.seed, i)";
  return j;
}

SweepSpec sweep_spec_from_manifest(const std::string& manifest_text, const std::string& source) {
  const nlohmann::json m = nlohmann::json::parse(manifest_text, nullptr, false);
  const auto hash = sweep_manifest_hash(manifest_text);
  if (!hash) throw InputError(source, "", "expected a sweep manifest (sweep-spec.json written by relsafe sweep)");
  try {
    const nlohmann::json& j = m.at("spec");
    SweepSpec spec;
    spec.spec_file = source;
    spec.hash = *hash;
    spec.name = j.at("name").get<std::string>();
    spec.base = spec.base_path = j.at("base").get<std::string>();
    spec.base_is_scenario = j.at("base_kind").get<std::string>() == "scenario";
    spec.variant = j.value("variant", "");
    if (j.contains("sample")) {
      const auto& s = j.at("sample");
      SweepSample sample;
      sample.method = s.at("method").get<std::string>();
      sample.count = s.at("count").get<long long>();
      sample.seed = s.at("seed").get<std::uint64_t>();
      for (const auto& b : s.at("box")) {
        sample.keys.push_back(b.at("key").get<std::string>());
        sample.box.emplace_back(b.at("lo").get<double>(), b.at("hi").get<double>());
        sample.shift.push_back(b.at("shift").get<double>());
      }
      spec.sample = std::move(sample);
    } else {
      for (const auto& a : j.at("axes"))
        spec.axes.push_back({a.at("key").get<std::string>(), a.at("kind").get<std::string>(),
                             a.at("values").get<std::vector<double>>()});
    }
    const auto& c = j.at("compute");
    spec.claims = c.at("claims").get<std::vector<std::string>>();
    spec.feasibility = c.at("feasibility").get<bool>();
    spec.max_boxes = c.at("max_boxes").get<long>();
    spec.search_budget = c.at("search_budget").get<long>();
    spec.seed = c.at("seed").get<std::uint64_t>();
    if (c.contains("monte_carlo")) {
      const auto& mc = c.at("monte_carlo");
      spec.monte_carlo = SweepMonteCarlo{
          mc.at("runs").get<int>(), mc.at("seed").get<std::uint64_t>(), mc.at("confidence").get<double>(),
          mc.at("interval").get<std::string>() == "wilson" ? BinomialIntervalMethod::wilson
                                                           : BinomialIntervalMethod::clopper_pearson};
    }
    if (sweep_spec_json(spec) != j) throw InputError(source, "spec", "expected the spec echo relsafe sweep writes");
    return spec;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, "spec", std::string("expected the spec echo relsafe sweep writes: ") + e.what());
  }
}

SweepShard parse_sweep_shard(const std::string& text, const std::string& option) {
  const auto slash = text.find('/');
  const auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 7 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (slash == std::string::npos || !digits(text.substr(0, slash)) || !digits(text.substr(slash + 1)))
    throw InputError(option, "", fmt::format("expected i/N (0 <= i < N <= 1000000), got '{}'", text));
  SweepShard s{std::stoll(text.substr(0, slash)), std::stoll(text.substr(slash + 1))};
  if (s.count < 1 || s.count > 1'000'000 || s.index >= s.count)
    throw InputError(option, "", fmt::format("expected i/N with 0 <= i < N <= 1000000, got '{}'", text));
  return s;
}

}  // namespace relsafe::certify
