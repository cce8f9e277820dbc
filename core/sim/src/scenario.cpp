#include "relsafe/sim/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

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
  return kind == NoiseModel::Kind::uniform
             ? NoiseModel::uniform(v)
             : (kind == NoiseModel::Kind::gaussian ? NoiseModel::gaussian(v) : NoiseModel::none());
}

constexpr int kMaxRobots = 1000;
constexpr std::size_t kMaxRobotsWithoutRange = 200;

/// `holonomic`, or {kind: holonomic | unicycle, offset: l} with 0 < l < R (the barrier's R = ρ + l).
RobotModel read_model(const Field& f, double R) {
  RobotModel m;
  std::string kind;
  if (f.node.IsScalar()) {
    kind = f.string();
  } else {
    f.require_map();
    f.allow_keys({"kind", "offset"});
    kind = f.child("kind").string();
  }
  if (kind == "holonomic") {
    if (f.child("offset").present()) f.child("offset").fail("no offset for a holonomic robot");
    return m;
  }
  if (kind != "unicycle") (f.node.IsScalar() ? f : f.child("kind")).fail("one of holonomic, unicycle");
  const Field l = f.child("offset");
  if (!l.present()) l.fail(fmt::format("for a unicycle, the offset l of the filtered point, 0 < l < R = {:g} m", R));
  m.kind = RobotModelKind::unicycle;
  m.offset = l.number();
  if (!(m.offset > 0.0 && m.offset < R))
    l.fail(fmt::format("0 < l < R = {:g} m (the robots' radius is R - l, docs/swarm.md)", R));
  return m;
}

/// `swarm: {layout: circle_swap, count, radius, center}` or `{layout: random_swap, count, region, seed,
/// spacing}`: N robots and their goals, expanded deterministically (docs/swarm.md).
void generate_swarm(const Field& f, Scenario& sc) {
  f.require_map();
  const std::string layout = f.child("layout").string();
  const Field count = f.child("count");
  const long long n = count.integer();
  if (n < 2 || n > kMaxRobots) count.fail(fmt::format("an integer from 2 to {}", kMaxRobots));
  const auto N = static_cast<std::size_t>(n);
  sc.start.resize(N);
  sc.tasks.assign(N, RobotTask{});
  if (layout == "circle_swap") {
    f.allow_keys({"layout", "count", "radius", "center", "tags", "model"});
    const double radius = positive(f.child("radius"), f.child("radius").number());
    Vec2 center = Vec2::Zero();
    if (f.child("center").present()) {
      const auto c = f.child("center").numbers(2);
      center = Vec2(c[0], c[1]);
    }
    for (std::size_t k = 0; k < N; ++k) {
      // Robot k at angle 2πk/N, heading along the circle (tag lines along the body x axis lie across the
      // line to the robot opposite, as in §4.4.2); its goal is the antipode, same heading.
      const double th = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(N);
      const Vec2 u(std::cos(th), std::sin(th));
      const double heading = wrap_angle(th + 0.5 * std::numbers::pi);
      sc.start[k] = Pose2{center + radius * u, heading};
      sc.tasks[k].goal = Pose2{center - radius * u, heading};
    }
  } else if (layout == "random_swap") {
    f.allow_keys({"layout", "count", "region", "seed", "spacing", "tags", "model"});
    const Field reg = f.child("region");
    if (!reg.present() || !reg.node.IsSequence() || reg.node.size() != 2) reg.fail("[[x_lo, x_hi], [y_lo, y_hi]]");
    std::array<std::array<double, 2>, 2> box{};
    for (std::size_t a = 0; a < 2; ++a) {
      const auto v = reg.at(a).numbers(2);
      if (!(v[0] < v[1])) reg.at(a).fail("an interval [lo, hi] with lo < hi");
      box[a] = {v[0], v[1]};
    }
    const Field sp = f.child("spacing");
    const double spacing = sp.number_or(3.0 * sc.params.R);
    if (!(spacing >= 2.0 * sc.params.R)) sp.fail(fmt::format("a spacing of at least 2R = {:g} m", 2.0 * sc.params.R));
    const Field sd = f.child("seed");
    const long long seed = sd.present() ? sd.integer() : 1;
    if (seed < 0) sd.fail("an integer >= 0");
    // Starts: uniform in the region with a uniform heading, a draw kept when it is `spacing` away from every
    // kept one; goals: the starts along one random cycle (every robot moves, to another robot's start,
    // keeping its heading).
    Rng rng(static_cast<std::uint64_t>(seed));
    const long long max_draws = 1000LL * n;
    std::size_t placed = 0;
    for (long long draw = 0; placed < N && draw < max_draws; ++draw) {
      // One draw per statement (arguments are evaluated in an unspecified order), y first as GCC drew them.
      const double y = rng.uniform(box[1][0], box[1][1]);
      const Vec2 q(rng.uniform(box[0][0], box[0][1]), y);
      const double heading = rng.uniform(-std::numbers::pi, std::numbers::pi);
      bool ok = true;
      for (std::size_t k = 0; k < placed && ok; ++k) ok = (sc.start[k].p - q).norm() >= spacing;
      if (ok) sc.start[placed++] = Pose2{q, heading};
    }
    if (placed < N)
      reg.fail(fmt::format("a region where {} robots fit {:g} m apart ({} placed in {} draws)", n, spacing, placed,
                           max_draws));
    std::vector<std::size_t> order(N);
    for (std::size_t k = 0; k < N; ++k) order[k] = k;
    for (std::size_t k = N - 1; k > 0; --k)
      std::swap(order[k], order[static_cast<std::size_t>(rng.uniform01() * static_cast<double>(k + 1)) % (k + 1)]);
    for (std::size_t k = 0; k < N; ++k)
      sc.tasks[order[k]].goal = Pose2{sc.start[order[(k + 1) % N]].p, sc.start[order[k]].psi};
  } else {
    f.child("layout").fail("one of circle_swap, random_swap");
  }
}

/// Robots: a `robots:` list (any length N >= 2) or a `swarm:` generator; tags, models, sensing range
/// and shares (docs/swarm.md, "Scenario format"). Indices in the file are 1-based.
void read_robots(const Field& r, Scenario& sc) {
  const Field robots = r.child("robots"), swarm = r.child("swarm");
  const double R = sc.params.R;
  RobotModel default_model;
  if (const Field m = r.child("model"); m.present()) default_model = read_model(m, R);
  std::vector<Field> tag_fields, model_fields;
  if (robots.present() == swarm.present())
    (robots.present() ? swarm : robots)
        .fail("either a list of robots (each with start: [x, y, psi] and goal: [x, y, psi]) or a swarm: generator");
  if (robots.present()) {
    if (!robots.node.IsSequence() || robots.node.size() < 2 || robots.node.size() > kMaxRobots)
      robots.fail(
          fmt::format("a list of 2 to {} robots, each with start: [x, y, psi] and goal: [x, y, psi]", kMaxRobots));
    const std::size_t N = robots.node.size();
    sc.start.resize(N);
    sc.tasks.resize(N);
    for (std::size_t i = 0; i < N; ++i) {
      const Field rb = robots.at(i);
      rb.allow_keys({"start", "goal", "circle_phase", "circle_direction", "tags", "model"});
      sc.start[i] = read_pose(rb.child("start"));
      sc.tasks[i].goal = rb.child("goal").present() ? read_pose(rb.child("goal")) : sc.start[i];
      sc.tasks[i].circle_phase = rb.child("circle_phase").number_or(0.0);
      sc.tasks[i].circle_direction = rb.child("circle_direction").number_or(1.0);
      if (sc.tasks[i].circle_direction != 1.0 && sc.tasks[i].circle_direction != -1.0)
        rb.child("circle_direction").fail("1 or -1");
      tag_fields.push_back(rb.child("tags"));
      model_fields.push_back(rb.child("model"));
    }
  } else {
    generate_swarm(swarm, sc);
    tag_fields.assign(sc.start.size(), swarm.child("tags"));
    model_fields.assign(sc.start.size(), swarm.child("model"));
  }
  const std::size_t N = sc.start.size();
  sc.swarm.tags.resize(N);
  sc.swarm.model.assign(N, default_model);
  for (std::size_t i = 0; i < N; ++i) {
    const int role = parameter_role(static_cast<int>(i));
    sc.swarm.tags[i] = tag_fields[i].present() ? detail::read_tag_matrix(tag_fields[i])
                                               : (role == 0 ? sc.params.tags1 : sc.params.tags2);
    if (model_fields[i].present()) sc.swarm.model[i] = read_model(model_fields[i], R);
  }
  // Initial conditions in C: every pair at least 2R apart (O(N²) once, at load).
  const Field where = robots.present() ? robots : swarm;
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = i + 1; j < N; ++j)
      if ((sc.start[i].p - sc.start[j].p).norm() < 2.0 * R)
        (robots.present() ? robots.at(j).child("start") : where)
            .fail(fmt::format("start positions at least 2R = {:g} apart (initial conditions in C; robots {} and {} "
                              "start {:g} m apart)",
                              2 * R, i + 1, j + 1, (sc.start[i].p - sc.start[j].p).norm()));

  if (const Field sn = r.child("sensing"); sn.present()) {
    sn.allow_keys({"range"});
    const Field range = sn.child("range");
    if (range.present() && !(range.node.IsScalar() && range.node.Scalar() == "inf"))
      sc.swarm.sensing_range = positive(range, range.number());
    if (N == 2 && std::isfinite(sc.swarm.sensing_range))
      range.fail("inf for two robots (they always sense each other; the two-robot files hold the pair at every step)");
  }
  // Every robot keeps an estimator per neighbour in range: all N − 1 of them without a sensing range.
  if (N > kMaxRobotsWithoutRange && !std::isfinite(sc.swarm.sensing_range))
    r.child("sensing").child("range").fail(
        fmt::format("a finite sensing range for more than {} robots (got {} robots; each keeps an estimator per "
                    "neighbour in range)",
                    kMaxRobotsWithoutRange, N));
  if (const Field sh = r.child("shares"); sh.present()) {
    if (!sh.node.IsSequence()) sh.fail("a list of {pair: [i, j], w: [w_ij, w_ji]} (robots numbered from 1)");
    for (std::size_t k = 0; k < sh.node.size(); ++k) {
      const Field e = sh.at(k);
      e.allow_keys({"pair", "w"});
      const auto pr = e.child("pair").numbers(2);
      std::array<int, 2> ij{};
      for (std::size_t a = 0; a < 2; ++a) {
        if (!(pr[a] >= 1 && pr[a] <= static_cast<double>(N) && pr[a] == std::floor(pr[a])))
          e.child("pair").at(a).fail(fmt::format("a robot number from 1 to {}", N));
        ij[a] = static_cast<int>(pr[a]) - 1;
      }
      if (ij[0] == ij[1]) e.child("pair").fail("two different robots");
      const auto w = e.child("w").numbers(2);
      for (std::size_t a = 0; a < 2; ++a)
        if (!(w[a] >= 0.0 && w[a] <= 1.0)) e.child("w").at(a).fail("a share in [0, 1]");
      if (std::abs(w[0] + w[1] - 1.0) > 1e-9)
        e.child("w").fail(fmt::format("shares w_ij + w_ji = 1 (got {:g} + {:g})", w[0], w[1]));
      for (const PairShare& p : sc.swarm.shares)
        if ((p.i == ij[0] && p.j == ij[1]) || (p.i == ij[1] && p.j == ij[0]))
          e.child("pair").fail("a pair listed once in shares");
      sc.swarm.shares.push_back({ij[0], ij[1], w[0]});
    }
  }
}

/// The parts of a scenario that exist for two robots only.
void check_two_robot_features(const Field& r, const Scenario& sc) {
  if (robot_count(sc) == 2) return;
  if (sc.filter.family == Family::centralized)
    r.child("filter").child("family").fail("a decentralized family: centralized (Thm 4) is the two-robot reference");
  if (sc.controller.kind == ControllerKind::flocking)
    r.child("controller").child("kind").fail("proportional or circle: flocking follows the one other robot");
  if (sc.estimator.kind == EstimatorKind::offset)
    r.child("estimator").child("kind").fail("ekf or twin_ekf: offset replays a two-robot counterexample");
  // Per-pair lists follow one pair's layout (tags1 × tags2); two robots of the same parity have another.
  if (sc.estimator.ekf.bias.kind != RangeBias::Kind::none)
    r.child("estimator")
        .child("bias")
        .fail("no per-pair range bias with more than two robots (it lists one pair's antenna pairs)");
  if (sc.estimator.ekf.pair_variance.size() > 0)
    r.child("estimator")
        .fail("no per-pair range variances with more than two robots (they list one pair's antenna pairs)");
}

Scenario parse_scenario(const YAML::Node& root, const std::string& source, const std::string& params_source,
                        bool params_inline) {
  const Field r{root, source, ""};
  r.allow_keys({"name", "description", "params", "set", "robots", "swarm", "sensing", "shares", "model", "start_jitter",
                "controller", "estimator", "noise", "disturbance", "filter", "simulation", "variants"});
  Scenario sc;
  sc.source = source;
  sc.name = r.child("name").present() ? r.child("name").string() : std::filesystem::path(source).stem().string();
  sc.description = r.child("description").present() ? r.child("description").string() : "";

  const Field p = r.child("params");
  if (!p.present() || !p.node.IsMap()) p.fail("a parameter set (a mapping, or the path of a parameter-set file)");
  sc.params =
      detail::parse_parameter_set(Field{p.node, params_inline ? source : params_source, params_inline ? "params" : ""});

  read_robots(r, sc);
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
      tw.allow_keys({"prior_weight", "weight_floor", "resolve_weight", "constraint_weight", "reseed", "mirror_minority",
                     "nis_window", "nis_warmup", "motion_gate", "release_updates"});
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
    f.allow_keys({"family", "activation_range", "iss_decay", "moment_inflation", "sampled_data"});
    if (f.child("sampled_data").present()) sc.filter.sampled_data = f.child("sampled_data").boolean();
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
    s.allow_keys({"duration", "runs", "seed", "goal_tolerance", "deadlock"});
    if (const Field dl = s.child("deadlock"); dl.present()) {
      dl.allow_keys({"progress", "time"});
      sc.swarm.deadlock_progress =
          positive(dl.child("progress"), dl.child("progress").number_or(sc.swarm.deadlock_progress));
      sc.swarm.deadlock_time = positive(dl.child("time"), dl.child("time").number_or(sc.swarm.deadlock_time));
    }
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
  check_two_robot_features(r, sc);
  // The simulator runs llround(duration / Ts) steps after the initial one.
  if (const double steps = sc.duration / sc.estimator.Ts; !(steps >= 0.5 && steps < kMaxStepsPerRun + 0.5))
    r.child("simulation")
        .child("duration")
        .fail(fmt::format("a duration of 1 to {} sample periods Ts = {:g} s (duration / Ts = {:g})", kMaxStepsPerRun,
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
    f.fail(
        "a name of 1 to 64 characters from A-Z a-z 0-9 . _ + -, not starting with '.' or '-' and not ending in "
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

double pair_share(const Scenario& sc, int i, int j) {
  for (const PairShare& p : sc.swarm.shares) {
    if (p.i == i && p.j == j) return p.w_ij;
    if (p.i == j && p.j == i) return 1.0 - p.w_ij;
  }
  return sc.params.w[static_cast<std::size_t>(i < j ? 0 : 1)];
}

std::vector<Scenario> load_scenario(const std::string& path, const ScenarioLoadOptions& opt) {
  return parse_scenario(read_input_file(path, "scenario"), path, opt);
}

std::vector<Scenario> parse_scenario(const std::string& yaml_text, const std::string& path,
                                     const ScenarioLoadOptions& opt) {
  YAML::Node root = detail::parse_yaml_text(yaml_text, path);
  std::string params_source = path;
  const bool params_inline = !root["params"].IsScalar();
  if (!params_inline) {
    const std::filesystem::path ref = root["params"].Scalar();
    const std::filesystem::path full = ref.is_absolute() ? ref : std::filesystem::path(path).parent_path() / ref;
    params_source = full.lexically_normal().string();
    if (std::error_code ec; !std::filesystem::is_regular_file(params_source, ec))  // the scenario's key named
      throw InputError(path, "params",
                       fmt::format("a readable parameter-set file (relative to the scenario's directory), got '{}'"
                                   " (resolved: {})",
                                   ref.string(), params_source));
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
        from_command_line =
            from_command_line || tree_key == k || tree_key.rfind(k + ".", 0) == 0 || tree_key.rfind(k + "[", 0) == 0;
      }
      if (tree_key.empty() || from_command_line) throw;
      rethrow_blamed(e, tree_key, blame, path);
    }
  }
  return out;
}

}  // namespace relsafe
