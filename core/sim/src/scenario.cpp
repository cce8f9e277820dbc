#include "relsafe/sim/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "estimator_fields.hpp"
#include "params_internal.hpp"
#include "relsafe/sim/input_text.hpp"
#include "yaml_fields.hpp"

namespace relsafe {
using detail::Field;
using detail::nonnegative;
using detail::positive;

namespace {

constexpr double kMaxNoiseScale = 1e3;  // m, m/s or rad/s: half-widths and sigmas of the scenario's noises

Pose2 read_pose(const Field& f) {
  const auto v = f.numbers(3);
  return Pose2{Vec2(v[0], v[1]), v[2]};
}

/// A number (times the identity) or a list of `n` numbers (the diagonal), all > 0.
template <int N>
Eigen::Matrix<double, N, 1> read_diagonal(const Field& f) {
  Eigen::Matrix<double, N, 1> d;
  if (f.present() && f.node.IsSequence()) {
    const auto v = f.numbers(N);
    for (int i = 0; i < N; ++i) d(i) = positive(f.at(static_cast<std::size_t>(i)), v[static_cast<std::size_t>(i)]);
  } else {
    d.setConstant(positive(f, f.number()));
  }
  return d;
}

NoiseModel read_velocity_part(const Field& f, const char* key, NoiseModel::Kind kind) {
  const Field s = f.child(key);
  const double v = nonnegative(s, s.number());
  return kind == NoiseModel::Kind::uniform ? NoiseModel::uniform(v)
                                           : (kind == NoiseModel::Kind::gaussian ? NoiseModel::gaussian(v)
                                                                                 : NoiseModel::none());
}

Scenario parse_scenario(const YAML::Node& root, const std::string& source, const std::string& params_source,
                        bool params_inline) {
  const Field r{root, source, ""};
  r.allow_keys({"name", "description", "params", "set", "robots", "start_jitter", "controller", "estimator", "noise",
                "disturbance", "filter", "simulation", "variants"});
  Scenario sc;
  sc.source = source;
  sc.name = r.child("name").present() ? r.child("name").string() : std::filesystem::path(source).stem().string();
  sc.description = r.child("description").present() ? r.child("description").string() : "";

  const Field p = r.child("params");
  if (!p.present() || !p.node.IsMap()) p.fail("a parameter set (a mapping, or the path of a parameter-set file)");
  sc.params = detail::parse_parameter_set(Field{p.node, params_inline ? source : params_source, params_inline ? "params" : ""});

  const Field robots = r.child("robots");
  if (!robots.present() || !robots.node.IsSequence() || robots.node.size() != 2)
    robots.fail("a list of two robots, each with start: [x, y, psi] and goal: [x, y, psi]");
  for (std::size_t i = 0; i < 2; ++i) {
    const Field rb = robots.at(i);
    rb.allow_keys({"start", "goal", "circle_phase", "circle_direction"});
    sc.start[i] = read_pose(rb.child("start"));
    sc.tasks[i].goal = rb.child("goal").present() ? read_pose(rb.child("goal")) : sc.start[i];
    sc.tasks[i].circle_phase = rb.child("circle_phase").number_or(0.0);
    sc.tasks[i].circle_direction = rb.child("circle_direction").number_or(1.0);
    if (sc.tasks[i].circle_direction != 1.0 && sc.tasks[i].circle_direction != -1.0)
      rb.child("circle_direction").fail("1 or -1");
  }
  if ((sc.start[0].p - sc.start[1].p).norm() < 2.0 * sc.params.R)
    robots.fail(fmt::format("start positions at least 2R = {:g} apart (initial conditions in C)", 2 * sc.params.R));
  sc.start_jitter = nonnegative(r.child("start_jitter"), r.child("start_jitter").number_or(0.0));

  const Field c = r.child("controller");
  if (c.present()) {
    c.allow_keys({"kind", "Kp", "circle", "k_sync"});
    const std::string kind = c.child("kind").present() ? c.child("kind").string() : "proportional";
    if (kind == "proportional") sc.controller.kind = ControllerKind::proportional;
    else if (kind == "circle") sc.controller.kind = ControllerKind::circle;
    else if (kind == "flocking") sc.controller.kind = ControllerKind::flocking;
    else c.child("kind").fail("one of proportional, circle, flocking");
    if (c.child("Kp").present()) sc.controller.Kp = read_diagonal<3>(c.child("Kp"));
    if (const Field ci = c.child("circle"); ci.present()) {
      ci.allow_keys({"center", "radius", "rate"});
      if (ci.child("center").present()) {
        const auto cc = ci.child("center").numbers(2);
        sc.controller.circle_center = Vec2(cc[0], cc[1]);
      }
      sc.controller.circle_radius = positive(ci.child("radius"), ci.child("radius").number_or(2.0));
      sc.controller.circle_rate = positive(ci.child("rate"), ci.child("rate").number_or(0.1));
    }
    sc.controller.k_sync = nonnegative(c.child("k_sync"), c.child("k_sync").number_or(1.0));
  }

  const Field e = r.child("estimator");
  if (e.present()) {
    std::vector<std::string> keys{"kind", "error", "Ts", "Q", "V", "P0", "beta", "init", "twin"};
    keys.insert(keys.end(), std::begin(detail::kEstimatorOptionKeys), std::end(detail::kEstimatorOptionKeys));
    e.allow_keys(keys);
    const std::string kind = e.child("kind").present() ? e.child("kind").string() : "ekf";
    if (kind == "ekf") sc.estimator.kind = EstimatorKind::ekf;
    else if (kind == "offset") sc.estimator.kind = EstimatorKind::offset;
    else if (kind == "twin_ekf") sc.estimator.kind = EstimatorKind::twin_ekf;
    else e.child("kind").fail("one of ekf, offset, twin_ekf");
    if (const Field tw = e.child("twin"); tw.present()) {
      // Read for every kind (so that one --set reaches all variants); used by twin_ekf only.
      tw.allow_keys({"prior_weight", "weight_floor", "resolve_weight", "constraint_weight", "reseed",
                     "mirror_minority", "nis_window", "nis_warmup", "motion_gate", "release_updates"});
      TwinEkfConfig& t = sc.estimator.twin;
      t.prior_twin_weight = detail::in_open_unit(tw.child("prior_weight"), tw.child("prior_weight").number_or(0.5));
      t.weight_floor = detail::in_open_unit(tw.child("weight_floor"), tw.child("weight_floor").number_or(1e-6));
      t.resolve_weight = detail::in_open_unit(tw.child("resolve_weight"), tw.child("resolve_weight").number_or(0.99));
      t.constraint_weight =
          detail::in_open_unit(tw.child("constraint_weight"), tw.child("constraint_weight").number_or(0.01));
      if (tw.child("reseed").present()) t.reseed = tw.child("reseed").boolean();
      if (tw.child("mirror_minority").present()) t.mirror_minority = tw.child("mirror_minority").boolean();
      t.nis_window = nonnegative(tw.child("nis_window"), tw.child("nis_window").number_or(20.0));
      t.motion_gate = nonnegative(tw.child("motion_gate"), tw.child("motion_gate").number_or(9.0));
      if (tw.child("nis_warmup").present()) t.nis_warmup = tw.child("nis_warmup").boolean();
      t.release_updates = nonnegative(tw.child("release_updates"),
                                      tw.child("release_updates").number_or(TwinEkfConfig{}.release_updates));
      if (!(t.weight_floor < t.constraint_weight && t.constraint_weight < 0.5 && 0.5 < t.resolve_weight))
        tw.fail("weight_floor < constraint_weight < 0.5 < resolve_weight");
    }
    if (const Field err = e.child("error"); sc.estimator.kind == EstimatorKind::offset) {
      if (!err.present() || !err.node.IsSequence() || err.node.size() != 2)
        err.fail("for kind offset, the two robots' errors e = p - p_hat in their own frames: [[ex, ey], [ex, ey]]");
      for (std::size_t i = 0; i < 2; ++i) {
        const auto xy = err.at(i).numbers(2);
        sc.estimator.offset_error[i] = Vec2(xy[0], xy[1]);
      }
    } else if (err.present()) {
      err.fail("no error offsets unless kind is offset");
    }
    sc.estimator.Ts = positive(e.child("Ts"), e.child("Ts").number_or(0.25));
    if (e.child("Q").present()) sc.estimator.ekf.Q = read_diagonal<6>(e.child("Q")).asDiagonal();
    if (e.child("V").present()) sc.estimator.ekf.range_variance = positive(e.child("V"), e.child("V").number());
    if (e.child("P0").present()) sc.estimator.P0 = read_diagonal<3>(e.child("P0")).asDiagonal();
    sc.estimator.ekf.beta = nonnegative(e.child("beta"), e.child("beta").number_or(0.0));
    const int num_ranges = sc.params.layout_for(0).num_ranges();
    apply_estimator_spec(detail::read_estimator_options(e, num_ranges, e.child("Q").present()), num_ranges,
                         sc.estimator.ekf, sc.estimator.P0);
    if (const Field in = e.child("init"); in.present()) {
      in.allow_keys({"kind", "scale"});
      const std::string k = in.child("kind").string();
      if (k == "truth") sc.estimator.init = InitialEstimate::truth;
      else if (k == "scaled") sc.estimator.init = InitialEstimate::scaled;
      else if (k == "sampled") sc.estimator.init = InitialEstimate::sampled;
      else if (k == "twin") sc.estimator.init = InitialEstimate::twin;
      else in.child("kind").fail("one of truth, scaled, sampled, twin");
      if (sc.estimator.init == InitialEstimate::twin &&
          (!twin_structure(sc.params.layout_for(0)).exists() || !twin_structure(sc.params.layout_for(1)).exists()))
        in.child("kind").fail("a layout with a mirror twin for kind twin (" +
                              twin_structure(sc.params.layout_for(0)).describe() + ")");
      sc.estimator.init_scale = in.child("scale").number_or(0.9);
    }
  }

  const Field n = r.child("noise");
  if (n.present()) {
    n.allow_keys({"velocity", "position_feedback"});
    if (const Field v = n.child("velocity"); v.present()) {
      v.require_map();
      const std::string k = v.child("kind").string();
      NoiseModel::Kind kind = NoiseModel::Kind::none;
      if (k == "uniform") kind = NoiseModel::Kind::uniform;
      else if (k == "gaussian") kind = NoiseModel::Kind::gaussian;
      else if (k != "none") v.child("kind").fail("one of none, uniform, gaussian");
      if (kind == NoiseModel::Kind::none) {
        v.allow_keys({"kind"});
        sc.noise.velocity_linear = sc.noise.velocity_angular = NoiseModel::none();
      } else {
        v.allow_keys({"kind", "linear", "angular"});
        sc.noise.velocity_linear = read_velocity_part(v, "linear", kind);
        sc.noise.velocity_angular = read_velocity_part(v, "angular", kind);
      }
    }
    if (const Field pf = n.child("position_feedback"); pf.present())
      sc.noise.position_feedback = detail::read_noise(pf, "half_width", "sigma", kMaxNoiseScale);
  }

  if (const Field d = r.child("disturbance"); d.present()) {
    d.allow_keys({"amplitude", "frequency"});
    sc.disturbance.amplitude = nonnegative(d.child("amplitude"), d.child("amplitude").number_or(0.0));
    sc.disturbance.frequency = d.child("frequency").number_or(2.0);
  }

  if (const Field f = r.child("filter"); f.present()) {
    f.allow_keys({"family", "activation_range", "iss_decay", "moment_inflation"});
    if (f.child("family").present()) {
      const auto fam = family_from_name(f.child("family").string());
      if (!fam) f.child("family").fail("one of " + family_list());
      sc.filter.family = *fam;
    }
    sc.filter.activation_range = positive(f.child("activation_range"), f.child("activation_range").number_or(2.0));
    sc.filter.iss_decay = nonnegative(f.child("iss_decay"), f.child("iss_decay").number_or(0.0));
    sc.filter.moment_inflation = positive(f.child("moment_inflation"), f.child("moment_inflation").number_or(1.0));
  }

  if (const Field s = r.child("simulation"); s.present()) {
    s.allow_keys({"duration", "runs", "seed", "goal_tolerance"});
    sc.duration = positive(s.child("duration"), s.child("duration").number_or(150.0));
    if (s.child("runs").present()) {
      const long long runs = s.child("runs").integer();
      if (runs < 1 || runs > 1000000) s.child("runs").fail("an integer from 1 to 1000000");
      sc.runs = static_cast<int>(runs);
    }
    if (s.child("seed").present()) {
      const long long seed = s.child("seed").integer();
      if (seed < 0) s.child("seed").fail("an integer >= 0");
      sc.seed = static_cast<std::uint64_t>(seed);
    }
    sc.goal_tolerance = positive(s.child("goal_tolerance"), s.child("goal_tolerance").number_or(0.25));
  }
  // The simulator runs llround(duration / Ts) steps after the initial one.
  if (const double steps = sc.duration / sc.estimator.Ts; !(steps >= 0.5 && steps < kMaxStepsPerRun + 0.5))
    r.child("simulation").child("duration").fail(
        fmt::format("a duration of 1 to {} sample periods Ts = {:g} s (duration / Ts = {:g})", kMaxStepsPerRun,
                    sc.estimator.Ts, steps));
  return sc;
}

/// A variant's name is the name of its directory in an output directory, beside the files written
/// there (summary.json, the figures' .gp and .png, ...): one plain path component, unique ignoring case.
void check_variant_name(const Field& f, const std::string& name, std::vector<std::string>& seen_lowercase) {
  bool ok = !name.empty() && name.size() <= 64 && name.front() != '.' && name.front() != '-';
  std::string lower;
  for (const char c : name) {
    const bool letter = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
    ok = ok && (letter || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '+' || c == '-');
    lower += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  }
  for (const char* ext : {".json", ".csv", ".gp", ".png", ".log"}) ok = ok && !lower.ends_with(ext);
  if (!ok)
    f.fail("a name of 1 to 64 characters from A-Z a-z 0-9 . _ + -, not starting with '.' or '-' and not ending in "
           ".json, .csv, .gp, .png or .log (it names the variant's directory in the output)");
  if (std::find(seen_lowercase.begin(), seen_lowercase.end(), lower) != seen_lowercase.end())
    f.fail("a variant name used once (names that differ only in case count as the same)");
  seen_lowercase.push_back(lower);
}

bool variant_sets(const YAML::Node& variant, const std::string& key) {
  const YAML::Node set = variant["set"];
  if (!set.IsMap()) return false;
  for (const auto& kv : set)
    if (kv.first.Scalar() == key) return true;
  return false;
}

/// An assignment of the file itself (its own `set:` or a variant's): an error in the key it set is the
/// file's, at that assignment.
struct FileAssignment {
  std::string key;      ///< dotted key in the scenario tree, e.g. params.safety.R
  std::string written;  ///< where it is written, e.g. set.params.safety.R or variants[1].set.filter.family
};

/// Rethrows `e` against the file's assignment that set the key (or a mapping above it), if one did.
[[noreturn]] void rethrow_blamed(const InputError& e, const std::string& tree_key,
                                 const std::vector<FileAssignment>& assignments, const std::string& path) {
  for (auto it = assignments.rbegin(); it != assignments.rend(); ++it) {
    const std::string& k = it->key;
    if (tree_key == k || (tree_key.size() > k.size() && tree_key.compare(0, k.size(), k) == 0 &&
                          (tree_key[k.size()] == '.' || tree_key[k.size()] == '[')))
      throw InputError(path, it->written + tree_key.substr(k.size()), e.expected());
  }
  throw e;
}

std::vector<std::pair<std::string, std::string>> set_assignments(const Field& set) {
  set.require_map();
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& kv : set.node) {
    YAML::Emitter em;
    em << YAML::Flow << kv.second;
    out.emplace_back(kv.first.Scalar(), em.c_str());
  }
  return out;
}

}  // namespace

std::vector<Scenario> load_scenario(const std::string& path, const ScenarioLoadOptions& opt) {
  return parse_scenario(read_input_file(path, "scenario"), path, opt);
}

std::vector<Scenario> parse_scenario(const std::string& yaml_text, const std::string& path, const ScenarioLoadOptions& opt) {
  YAML::Node root = detail::parse_yaml_text(yaml_text, path);
  std::string params_source = path;
  const bool params_inline = !root["params"].IsScalar();
  if (!params_inline) {
    const std::filesystem::path ref = root["params"].Scalar();
    const std::filesystem::path full = ref.is_absolute() ? ref : std::filesystem::path(path).parent_path() / ref;
    params_source = full.lexically_normal().string();
    root["params"] = detail::load_yaml_file(params_source, "parameter set");
  }
  std::vector<FileAssignment> assignments;
  // A scenario's own `set:` adjusts the parameter set it references (same form as a variant's set).
  if (const Field own{root["set"], path, "set"}; own.present()) {
    for (const auto& [key, value] : set_assignments(own)) {
      detail::apply_override(root, key + "=" + value, path + " (set)");
      assignments.push_back({key, "set." + key});
    }
    root.remove("set");
  }
  for (const auto& o : opt.overrides) {
    const std::string key = o.substr(0, o.find('='));
    for (const char* fixed : {"variants", "set"})
      if (key == fixed || key.rfind(std::string(fixed) + ".", 0) == 0)
        throw InputError("--set", key,
                         fmt::format("expected a scenario key other than '{}' (the file's own {}; choose a variant "
                                     "with --variant NAME, or set the keys it sets directly)",
                                     fixed, fixed == std::string("set") ? "overrides" : "variants"));
  }
  std::string source = path;
  if (!opt.overrides.empty() || !opt.filter.empty()) source += " (with command-line overrides)";
  for (const auto& o : opt.overrides)
    if (o.rfind("params.", 0) == 0) params_source += " (with --set overrides)";

  // Variants: each is {name, description, set: {dotted.key: value}}.
  struct VariantSpec {
    std::string name;
    std::size_t index = 0;
    std::vector<std::pair<std::string, std::string>> sets;
  };
  std::vector<VariantSpec> specs;
  const Field vars{root["variants"], path, "variants"};
  std::vector<std::string> names;
  if (vars.present()) {
    if (!vars.node.IsSequence() || vars.node.size() == 0) vars.fail("a non-empty list of {name, set} entries");
    for (std::size_t i = 0; i < vars.node.size(); ++i) {
      const Field v = vars.at(i);
      v.allow_keys({"name", "description", "set"});
      VariantSpec spec{v.child("name").string(), i, {}};
      if (v.child("description").present()) v.child("description").string();
      check_variant_name(v.child("name"), spec.name, names);
      if (!opt.filter.empty() && variant_sets(v.node, "filter.family")) continue;
      if (const Field s = v.child("set"); s.present()) spec.sets = set_assignments(s);
      specs.push_back(std::move(spec));
    }
  }
  if (specs.empty()) specs.push_back({opt.filter.empty() ? std::string() : opt.filter, 0, {}});
  if (!opt.only_variant.empty()) {
    std::erase_if(specs, [&](const VariantSpec& s) { return s.name != opt.only_variant; });
    if (specs.empty()) throw InputError(path, "variants", "no variant named '" + opt.only_variant + "'");
  }

  std::vector<Scenario> out;
  for (const auto& spec : specs) {
    YAML::Node tree = YAML::Clone(root);
    std::vector<FileAssignment> blame = assignments;
    for (const auto& [key, value] : spec.sets) {
      detail::apply_override(tree, key + "=" + value, path + " (variant '" + spec.name + "')");
      blame.push_back({key, fmt::format("variants[{}].set.{}", spec.index, key)});
    }
    for (const auto& o : opt.overrides) detail::apply_override(tree, o, "--set");
    if (!opt.filter.empty()) detail::apply_override(tree, "filter.family=" + opt.filter, "--filter");
    try {
      Scenario sc = parse_scenario(tree, source, params_source, params_inline);
      sc.variant = spec.name;
      out.push_back(std::move(sc));
    } catch (const InputError& e) {
      // Only errors in the file's own text are re-blamed; one in a key a command-line override set stays as it is.
      bool from_command_line = false;
      std::string tree_key;
      if (e.source() == source) tree_key = e.key();
      else if (!params_inline && e.source() == params_source) tree_key = "params." + e.key();
      for (const auto& o : opt.overrides) {
        const std::string k = o.substr(0, o.find('='));
        from_command_line = from_command_line || tree_key == k || tree_key.rfind(k + ".", 0) == 0 ||
                            tree_key.rfind(k + "[", 0) == 0;
      }
      if (tree_key.empty() || from_command_line) throw;
      rethrow_blamed(e, tree_key, blame, path);
    }
  }
  return out;
}

}  // namespace relsafe
