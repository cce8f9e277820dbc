#include "relsafe/sim/synthetic_log.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <vector>

#include "params_internal.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/core/relative_dynamics.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/uwb_log.hpp"
#include "yaml_fields.hpp"

namespace relsafe {

namespace {

using detail::Field;

double in_range(const Field& f, double dflt, double lo, double hi, bool lo_open, const char* what) {
  const double v = f.number_or(dflt);
  if (!std::isfinite(v) || (lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi))
    f.fail(fmt::format("{} in {}{}, {}]", what, lo_open ? "(" : "[", lo, hi));
  return v;
}

}  // namespace

SyntheticLogSpec load_synthetic_log_spec(const std::string& path) {
  const Field root{detail::load_yaml_file(path, "synthetic log spec"), path, ""};
  root.allow_keys(
      {"params", "duration", "seed", "rows", "motion", "bias", "error", "odometry", "mocap", "std_columns"});
  SyntheticLogSpec s;
  const Field p = root.child("params");
  if (!p.present()) p.fail("the parameter set's file (relative to this file)");
  const std::filesystem::path ref = p.string();
  s.params_file =
      (ref.is_absolute() ? ref : std::filesystem::path(path).parent_path() / ref).lexically_normal().string();
  s.duration = in_range(root.child("duration"), s.duration, 0.0, 1e7, true, "seconds");
  if (const Field sd = root.child("seed"); sd.present()) {
    const long long v = sd.integer();
    if (v < 0) sd.fail("an integer >= 0");
    s.seed = static_cast<std::uint64_t>(v);
  }
  if (const Field r = root.child("rows"); r.present()) {
    r.allow_keys({"rate", "window", "sample_rate"});
    s.row_rate = in_range(r.child("rate"), s.row_rate, 0.0, 1000.0, true, "rows per second");
    s.sample_rate = in_range(r.child("sample_rate"), s.sample_rate, 0.0, 10000.0, true, "samples per second");
    s.window = in_range(r.child("window"), 1.0 / s.row_rate, 0.0, 1.0 / s.row_rate, true,
                        "seconds averaged per row, at most 1/rate");
    if (s.window * s.sample_rate < 1.0) r.child("window").fail("a window that holds at least one sample");
  }
  if (const Field m = root.child("motion"); m.present()) {
    m.allow_keys({"arena", "speed", "max_turn_rate", "keep_apart", "encounter"});
    s.keep_apart = in_range(m.child("keep_apart"), s.keep_apart, 0.0, 100.0, false, "m");
    s.arena = in_range(m.child("arena"), s.arena, 0.0, 1e4, true, "a half-width in m");
    if (const Field sp = m.child("speed"); sp.present()) {
      const auto v = sp.numbers(2);
      if (!(v[0] > 0.0 && v[0] <= v[1] && v[1] <= 10.0)) sp.fail("[min, max] m/s with 0 < min <= max <= 10");
      s.speed_min = v[0];
      s.speed_max = v[1];
    }
    s.max_turn_rate = in_range(m.child("max_turn_rate"), s.max_turn_rate, 0.0, 20.0, true, "rad/s");
    if (const Field e = m.child("encounter"); e.present()) {
      e.allow_keys({"period", "duration", "offset"});
      s.encounter_period = in_range(e.child("period"), s.encounter_period, 0.0, 1e7, false, "seconds (0: none)");
      s.encounter_duration = in_range(e.child("duration"), s.encounter_duration, 0.0, 1e7, true, "seconds");
      s.encounter_offset = in_range(e.child("offset"), s.encounter_offset, 0.0, 100.0, false, "m");
    }
  }
  if (const Field b = root.child("bias"); b.present()) {
    b.allow_keys({"near", "far", "pair_sigma"});
    for (const bool near : {true, false}) {
      const Field f = b.child(near ? "near" : "far");
      if (!f.present()) continue;
      const auto v = f.numbers(2);
      if (!(v[0] >= 0.0 && v[0] <= 1e3 && std::abs(v[1]) <= 10.0)) f.fail("[distance m >= 0, bias m (|b| <= 10)]");
      (near ? s.bias_near_distance : s.bias_far_distance) = v[0];
      (near ? s.bias_near : s.bias_far) = v[1];
    }
    if (!(s.bias_near_distance < s.bias_far_distance)) b.child("far").fail("a distance beyond the near one");
    s.pair_sigma = in_range(b.child("pair_sigma"), s.pair_sigma, 0.0, 10.0, false, "m");
  }
  if (const Field e = root.child("error"); e.present()) {
    e.allow_keys({"sigma", "correlation", "time_constant", "sample_sigma"});
    s.error_sigma = in_range(e.child("sigma"), s.error_sigma, 0.0, 10.0, false, "m");
    s.correlation = in_range(e.child("correlation"), s.correlation, 0.0, 1.0, false, "a fraction");
    s.time_constant = in_range(e.child("time_constant"), s.time_constant, 0.0, 1e6, true, "seconds");
    s.sample_sigma = in_range(e.child("sample_sigma"), s.sample_sigma, 0.0, 10.0, false, "m");
  }
  if (const Field o = root.child("odometry"); o.present()) {
    o.allow_keys({"linear", "angular"});
    s.odometry_linear = in_range(o.child("linear"), s.odometry_linear, 0.0, 10.0, false, "m/s");
    s.odometry_angular = in_range(o.child("angular"), s.odometry_angular, 0.0, 10.0, false, "rad/s");
  }
  if (const Field o = root.child("mocap"); o.present()) {
    o.allow_keys({"position", "heading"});
    s.mocap_position = in_range(o.child("position"), s.mocap_position, 0.0, 10.0, false, "m");
    s.mocap_heading = in_range(o.child("heading"), s.mocap_heading, 0.0, 10.0, false, "rad");
  }
  if (const Field c = root.child("std_columns"); c.present()) s.std_columns = c.boolean();
  if (static_cast<double>(s.duration) * s.sample_rate > 2e9) root.child("duration").fail("at most 2e9 samples");
  return s;
}

namespace {

/// b(d): b_near up to d_near, b_far from d_far, linear between.
double distance_bias(const SyntheticLogSpec& s, double d) {
  if (d <= s.bias_near_distance) return s.bias_near;
  if (d >= s.bias_far_distance) return s.bias_far;
  const double f = (d - s.bias_near_distance) / (s.bias_far_distance - s.bias_near_distance);
  return s.bias_near + f * (s.bias_far - s.bias_near);
}

/// A differential-drive robot driving to waypoints (no lateral velocity, |ω| ≤ max_turn_rate).
struct Driver {
  Pose2 pose;
  Vec2 waypoint = Vec2::Zero();
  double speed = 0.3;
  void new_waypoint(const SyntheticLogSpec& s, Rng& rng) {
    // One draw per statement (arguments are evaluated in an unspecified order), y first as GCC drew them.
    const double y = rng.uniform(-s.arena, s.arena);
    waypoint = Vec2(rng.uniform(-s.arena, s.arena), y);
    speed = rng.uniform(s.speed_min, s.speed_max);
  }
  Twist2 command(const SyntheticLogSpec& s, const Vec2& target, double speed_cap) const {
    const Vec2 to = target - pose.p;
    const double err = wrap_angle(std::atan2(to.y(), to.x()) - pose.psi);
    Twist2 u;
    u.omega = std::clamp(3.0 * err, -s.max_turn_rate, s.max_turn_rate);
    u.v = Vec2(std::min(speed_cap, 1.5 * to.norm()) * std::max(std::cos(err), 0.0), 0.0);
    return u;
  }
};

}  // namespace

SyntheticLogSummary write_synthetic_log(const SyntheticLogSpec& s, const ParameterSet& ps,
                                        const std::string& params_ref,
                                        const std::function<void(const std::string&)>& write) {
  const TagLayout layout = ps.layout_for(0);
  const int nr = layout.num_ranges();
  Rng rng(s.seed);
  UwbLogHeader h;
  h.params_file = params_ref;
  const UwbLogColumns cols{UwbLogColumns::Truth::world, s.std_columns, false, false};
  std::string header = uwb_log_header(ps, h, cols);
  header.insert(
      header.find('\n') + 1,
      fmt::format("## synthetic log (relsafe synth-log): seed {}, {} s, {} rows/s of {} s windows of {} Hz "
                  "ranges, bias {} m at {} m to {} m at {} m, error std {} m with correlation {} across pairs\n",
                  s.seed, s.duration, s.row_rate, s.window, s.sample_rate, s.bias_near, s.bias_near_distance,
                  s.bias_far, s.bias_far_distance, s.error_sigma, s.correlation));
  write(header);

  std::array<Driver, 2> robot;
  robot[0].pose = {Vec2(-0.6 * s.arena, -0.3 * s.arena), 0.3};
  robot[1].pose = {Vec2(0.6 * s.arena, 0.4 * s.arena), 2.5};
  for (auto& r : robot) r.new_waypoint(s, rng);
  RangeVector offset(nr), unique = RangeVector::Zero(nr);
  for (int k = 0; k < nr; ++k) offset(k) = s.pair_sigma * rng.normal();
  double common = 0.0;
  const double dt = 1.0 / s.sample_rate, a = std::exp(-dt / s.time_constant), kick = std::sqrt(1.0 - a * a);
  const double sigma_common = s.error_sigma * std::sqrt(s.correlation);
  const double sigma_unique = s.error_sigma * std::sqrt(1.0 - s.correlation);
  // Start the processes in their stationary laws.
  common = sigma_common * rng.normal();
  for (int k = 0; k < nr; ++k) unique(k) = sigma_unique * rng.normal();

  SyntheticLogSummary sum;
  // Row j: the window [t_j − W/2, t_j + W/2) with t_j = W/2 + j/rate.
  long long j = 0;
  auto row_time = [&](long long row) { return 0.5 * s.window + static_cast<double>(row) / s.row_rate; };
  RangeVector acc = RangeVector::Zero(nr), acc2 = RangeVector::Zero(nr);
  int n_acc = 0;
  bool have_truth = false, have_pending = false;
  std::array<Pose2, 2> truth{};  // the current row's noisy mocap poses
  UwbLogRow pending;             // the previous row, written once the next row's truth gives its odometry
  std::array<Pose2, 2> pending_truth{};
  const long long samples = static_cast<long long>(std::floor(s.duration * s.sample_rate));
  auto mocap = [&](const Pose2& p) {
    const double ey = rng.normal();  // one draw per statement, y first (as in new_waypoint)
    const double ex = rng.normal();
    return Pose2{p.p + s.mocap_position * Vec2(ex, ey), wrap_angle(p.psi + s.mocap_heading * rng.normal())};
  };
  auto emit = [&](const std::array<Pose2, 2>* next_truth, double t_next) {
    if (!have_pending) return;
    for (int r = 0; r < 2; ++r) {
      Twist2 u;
      if (next_truth) {
        u = twist_between(pending_truth[static_cast<std::size_t>(r)], (*next_truth)[static_cast<std::size_t>(r)],
                          t_next - pending.t);
        const double ey = rng.normal();  // one draw per statement, y first (as in new_waypoint)
        u.v += s.odometry_linear * Vec2(rng.normal(), ey);
        u.omega += s.odometry_angular * rng.normal();
      }
      (r == 0 ? pending.u1 : pending.u2) = u;
    }
    write(uwb_log_row(pending, cols));
    ++sum.rows;
    have_pending = false;
  };
  for (long long i = 0; i <= samples; ++i) {
    const double t = static_cast<double>(i) * dt;
    const double t_row = row_time(j);
    if (!have_truth && t >= t_row) {
      truth = {mocap(robot[0].pose), mocap(robot[1].pose)};
      have_truth = true;
      const double d = (robot[1].pose.p - robot[0].pose.p).norm();
      if (d < sum.closest_distance) {
        sum.closest_distance = d;
        sum.closest_t = t;
      }
    }
    if (t >= t_row + 0.5 * s.window - 1e-9 * dt || i == samples) {
      if (n_acc > 0 && have_truth) {
        emit(&truth, t_row);
        pending = UwbLogRow{};
        pending.t = t_row;
        pending.ranges = acc / n_acc;
        if (s.std_columns) {
          pending.range_std.resize(nr);
          for (int k = 0; k < nr; ++k) {
            const double var = n_acc > 1 ? std::max(acc2(k) - acc(k) * acc(k) / n_acc, 0.0) / (n_acc - 1) : 0.0;
            pending.range_std(k) = std::sqrt(var / n_acc + sigma_unique * sigma_unique + 1e-12);
          }
        }
        pending.poses = truth;
        pending_truth = truth;
        have_pending = true;
      }
      acc.setZero();
      acc2.setZero();
      n_acc = 0;
      have_truth = false;
      ++j;
      if (row_time(j) - 0.5 * s.window > s.duration) break;
    }
    if (t >= row_time(j) - 0.5 * s.window) {  // a sample inside row j's window
      const RangeVector d = ranges(relative_state(robot[0].pose, robot[1].pose), layout);
      for (int k = 0; k < nr; ++k) {
        // Clamped at 0, as the window-averaged logs this imitates report (replay itself accepts negative ranges).
        const double m = std::max(
            d(k) + distance_bias(s, d(k)) + offset(k) + common + unique(k) + s.sample_sigma * rng.normal(), 0.0);
        acc(k) += m;
        acc2(k) += m * m;
      }
      ++n_acc;
    }
    // Error processes (first-order Gauss–Markov) and the robots, over one sample period.
    common = a * common + kick * sigma_common * rng.normal();
    for (int k = 0; k < nr; ++k) unique(k) = a * unique(k) + kick * sigma_unique * rng.normal();
    const bool encounter =
        s.encounter_period > 0.0 && t >= s.encounter_period && std::fmod(t, s.encounter_period) < s.encounter_duration;
    for (int r = 0; r < 2; ++r) {
      Driver& dr = robot[static_cast<std::size_t>(r)];
      Vec2 target = dr.waypoint;
      double cap = dr.speed;
      if (r == 1 && encounter) {  // alongside robot 1, to its left and a little ahead
        target = robot[0].pose.p + rotation(robot[0].pose.psi) * Vec2(0.3, s.encounter_offset);
        cap = s.speed_max;
      } else if ((dr.waypoint - dr.pose.p).norm() < 0.3) {
        dr.new_waypoint(s, rng);
      }
      // Keep apart: a robot heading towards the other within keep_apart + 0.5 m (keep_apart during an
      // encounter) drives away instead.
      const Vec2 away = dr.pose.p - robot[static_cast<std::size_t>(1 - r)].pose.p;
      const Vec2 heading(std::cos(dr.pose.psi), std::sin(dr.pose.psi));
      if (away.norm() < s.keep_apart + (encounter ? 0.0 : 0.5) && heading.dot(away) < 0.0) {
        target = dr.pose.p + away.normalized() + 0.5 * Vec2(-away.y(), away.x()).normalized();
        cap = s.speed_min;
      }
      const Twist2 u = dr.command(s, target, cap);
      sum.max_turn_rate = std::max(sum.max_turn_rate, std::abs(u.omega));
      dr.pose = integrate_pose(dr.pose, u, dt);
    }
  }
  emit(nullptr, 0.0);
  return sum;
}

}  // namespace relsafe
