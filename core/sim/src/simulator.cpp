#include "relsafe/sim/simulator.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <thread>

#include "relsafe/core/mirror_twin.hpp"
#include "relsafe/core/safety_qp.hpp"
#include "relsafe/core/twin_ekf.hpp"

namespace relsafe {

ConditionParams<double> condition_params_at(const Scenario& sc, int robot, double t) {
  ConditionParams<double> c = sc.params.condition_params(robot);
  if (sc.filter.iss_decay > 0.0) {
    c.M = sc.params.iss_M * std::exp(-sc.filter.iss_decay * t);
    c.Mdot = -sc.filter.iss_decay * c.M;
  }
  return c;
}

namespace {

RelState initial_estimate(const Scenario& sc, const RelState& truth, Rng& rng, const TwinStructure& ts) {
  switch (sc.estimator.init) {
    case InitialEstimate::truth: return truth;
    case InitialEstimate::scaled: return sc.estimator.init_scale * truth;
    case InitialEstimate::sampled:
    case InitialEstimate::twin: break;
  }
  const Mat3 L = sc.estimator.P0.llt().matrixL();
  const Vec3 z(rng.normal(), rng.normal(), rng.normal());
  const RelState x = truth + L * z;
  // A planted wrong-basin start: the mirror twin of the draw (the loader checked that the twin exists).
  if (sc.estimator.init == InitialEstimate::twin && ts.exists()) return mirror_twin(x, ts);
  return x;
}

}  // namespace

RunResult simulate_run(const Scenario& sc, std::uint64_t seed, StepSink* sink) {
  Rng rng(seed);
  const ParameterSet& ps = sc.params;
  const double Ts = sc.estimator.Ts;
  const int n_steps = static_cast<int>(std::llround(sc.duration / Ts));

  std::array<Pose2, 2> pose = sc.start;
  for (auto& p : pose) {
    p.p.x() += rng.uniform(-sc.start_jitter, sc.start_jitter);
    p.p.y() += rng.uniform(-sc.start_jitter, sc.start_jitter);
  }
  const std::array<TagLayout, 2> layout{ps.layout_for(0), ps.layout_for(1)};
  const std::array<TwinStructure, 2> twins{twin_structure(layout[0]), twin_structure(layout[1])};
  RunResult res;
  res.initial_estimate = {initial_estimate(sc, relative_state(pose[0], pose[1]), rng, twins[0]),
                          initial_estimate(sc, relative_state(pose[1], pose[0]), rng, twins[1])};
  if (sink) sink->begin(res.initial_estimate);
  // The scenario's estimator is written in robot 1's view; robot 2's is its swap (densities, per-pair vectors).
  const std::array<EkfConfig, 2> ekf_cfg{sc.estimator.ekf, sc.estimator.ekf.swapped(layout[0])};
  std::array<RelativeEkf, 2> ekf{RelativeEkf(layout[0], ekf_cfg[0], res.initial_estimate[0], sc.estimator.P0),
                                 RelativeEkf(layout[1], ekf_cfg[1], res.initial_estimate[1], sc.estimator.P0)};
  const bool offset_estimate = sc.estimator.kind == EstimatorKind::offset;
  const bool twin_estimate = sc.estimator.kind == EstimatorKind::twin_ekf;
  std::array<std::optional<TwinEkf>, 2> bank;  // the twin-aware estimator (twin_ekf.hpp), when chosen
  if (twin_estimate)
    for (int i = 0; i < 2; ++i)
      bank[i].emplace(layout[i], ekf_cfg[static_cast<std::size_t>(i)], sc.estimator.twin, res.initial_estimate[i],
                      sc.estimator.P0);
  auto position_covariance = [&](int i) -> Mat2 {
    return twin_estimate ? bank[i]->position_covariance() : ekf[i].position_covariance();
  };
  std::array<FilterConfig, 2> fcfg;
  for (int i = 0; i < 2; ++i) {
    fcfg[i].family = sc.filter.family;
    fcfg[i].box = ps.limits.v;
    fcfg[i].activation_range = sc.filter.activation_range;
    fcfg[i].moments_from_estimator = !offset_estimate;  // no covariance without an EKF: Thm 6 uses the set's moments
    fcfg[i].moment_inflation = sc.filter.moment_inflation;
  }
  const bool decentralized = sc.filter.family != Family::none && sc.filter.family != Family::centralized;

  RunSummary& s = res.summary;
  s.seed = seed;
  s.min_distance = std::numeric_limits<double>::infinity();
  std::array<QuantileSketch, 2> errors, near_errors;  // bounded memory (statistics.hpp)
  std::array<RunningStats, 2> err, head, nees;

  const double two_R = 2.0 * ps.R;
  for (int k = 0; k <= n_steps; ++k) {
    const double t = k * Ts;
    StepRecord rec;
    rec.t = t;
    rec.pose = pose;
    rec.rel_true = {relative_state(pose[0], pose[1]), relative_state(pose[1], pose[0])};
    rec.distance = rec.rel_true[0].head<2>().norm();

    // Measurement and update (each robot draws its own range noise).
    std::array<double, 2> min_range{};
    for (int i = 0; i < 2; ++i) {
      RangeVector d = ranges(rec.rel_true[i], layout[i]);
      for (Eigen::Index j = 0; j < d.size(); ++j) d(j) += ps.range_noise.sample(rng);
      min_range[i] = d.minCoeff();
      if (twin_estimate) {
        const TwinUpdateInfo tu = bank[i]->update(d);
        s.twin_switches += tu.switched ? 1 : 0;
        s.twin_reseeds += tu.reseeded ? 1 : 0;
      } else if (!offset_estimate) {
        ekf[i].update(d);
      }
      if (i == 0) {
        rec.num_ranges = static_cast<int>(d.size());
        for (Eigen::Index j = 0; j < d.size(); ++j) rec.ranges1[static_cast<std::size_t>(j)] = d(j);
      }
      if (offset_estimate) {
        // p̂ = p − e with e fixed in robot i's frame (§4.3 convention e = p − p̂); heading known.
        rec.rel_hat[i] = rec.rel_true[i];
        rec.rel_hat[i].head<2>() -= sc.estimator.offset_error[i];
      } else {
        rec.rel_hat[i] = twin_estimate ? bank[i]->state() : ekf[i].state();
      }
      rec.pos_error[i] = (rec.rel_true[i].head<2>() - rec.rel_hat[i].head<2>()).norm();
      rec.nees[i] = offset_estimate ? 0.0 : (twin_estimate ? bank[i]->nees(rec.rel_true[i]) : ekf[i].nees(rec.rel_true[i]));
      rec.trace_Ppp[i] = offset_estimate ? 0.0 : position_covariance(i).trace();
      // Wrong basin (docs/trust.md): the estimate nearer the twin of the truth than the truth.
      rec.wrong_basin[i] = in_wrong_basin(rec.rel_hat[i].head<2>(), rec.rel_true[i], twins[i]);
      if (twin_estimate) {
        double w_true = 0.0;
        for (int h = 0; h < bank[i]->hypothesis_count(); ++h)
          if (!in_wrong_basin(bank[i]->hypothesis(h).state().head<2>(), rec.rel_true[i], twins[i]))
            w_true += bank[i]->weight(h);
        rec.truth_basin_weight[i] = w_true;
      } else {
        rec.truth_basin_weight[i] = rec.wrong_basin[i] ? 0.0 : 1.0;
      }
      if (rec.wrong_basin[i]) {
        ++s.wrong_basin_steps[i];
        if (rec.distance < sc.filter.activation_range) ++s.wrong_basin_near_steps[i];
        if (s.first_wrong_basin_time < 0.0) s.first_wrong_basin_time = t;
      }
      errors[i].add(rec.pos_error[i]);
      if (rec.distance < sc.filter.activation_range) near_errors[i].add(rec.pos_error[i]);
      err[i].add(rec.pos_error[i]);
      head[i].add(wrap_angle(rec.rel_true[i](2) - rec.rel_hat[i](2)));
      nees[i].add(rec.nees[i]);
    }
    if (rec.distance < s.min_distance) {
      s.min_distance = rec.distance;
      s.min_distance_time = t;
    }
    if (rec.distance < two_R) ++s.collision_steps;

    if (k == n_steps) {
      if (sink) sink->step(rec, true);
      break;
    }

    // Nominal control from own-state feedback (possibly noisy, §5.2).
    std::array<Twist2, 2> u;
    for (int i = 0; i < 2; ++i) {
      Pose2 fb = pose[i];
      fb.p.x() += sc.noise.position_feedback.sample(rng);
      fb.p.y() += sc.noise.position_feedback.sample(rng);
      u[i] = nominal_control(sc.controller, sc.tasks[i], t, fb, rec.rel_hat[i], ps.limits);
      rec.v_ref[i] = u[i].v;
    }

    // Safety filter: decentralized on each robot's own estimate, or the centralized reference.
    if (sc.filter.family == Family::centralized) {
      const HalfPlane4<double> hp =
          centralized_halfplane<double>(rec.rel_true[0].head<2>(), rec.rel_true[1].head<2>(), ps.R, ps.alpha);
      Eigen::Vector4d vr, lo, hi;
      vr << u[0].v, u[1].v;
      lo << ps.limits.v.lo, ps.limits.v.lo;
      hi << ps.limits.v.hi, ps.limits.v.hi;
      const bool active = std::min(min_range[0], min_range[1]) < sc.filter.activation_range;
      Eigen::Vector4d v = vr.cwiseMax(lo).cwiseMin(hi);
      bool feasible = true;
      if (active) {
        const QpResult<4> qp = solve_box_halfplane_qp<4>(vr, hp.a, hp.b, lo, hi);
        v = qp.v;
        feasible = qp.feasible;
      }
      for (int i = 0; i < 2; ++i) {
        u[i].v = v.segment<2>(2 * i);
        rec.active[i] = active;
        rec.infeasible[i] = !feasible;
        rec.constraint_value[i] = hp.a.dot(v) - hp.b;
      }
    } else {
      for (int i = 0; i < 2; ++i) {
        fcfg[i].params = condition_params_at(sc, i, t);
        // The estimates the condition is enforced at: one, or every heavy hypothesis of the twin bank.
        std::array<HypothesisEstimate, TwinEkf::kMaxHypotheses> hyps{};
        int nh = 1;
        if (twin_estimate) {
          nh = bank[i]->hypothesis_count();
          for (int h = 0; h < nh; ++h)
            hyps[static_cast<std::size_t>(h)] = {bank[i]->hypothesis(h).state().head<2>(),
                                                 bank[i]->hypothesis(h).position_covariance(),
                                                 bank[i]->constraint_weight(h)};
          const HypothesesFilterOutput fo = filter_velocity_hypotheses(
              fcfg[i], u[i].v, std::span<const HypothesisEstimate>(hyps.data(), static_cast<std::size_t>(nh)),
              min_range[i], sc.estimator.twin.constraint_weight);
          u[i].v = fo.v;
          rec.active[i] = fo.active;
          rec.infeasible[i] = fo.active && !fo.feasible;
          rec.constraint_value[i] = fo.constraint_value;
          rec.hypotheses[i] = fo.count;
          nh = fo.count;
          for (int k = 0; k < fo.count; ++k)
            hyps[static_cast<std::size_t>(k)].p_hat =
                bank[i]->hypothesis(fo.hypothesis[static_cast<std::size_t>(k)]).state().head<2>();
          s.unresolved_steps += (fo.active && fo.count > 1) ? 1 : 0;
        } else {
          const FilterOutput fo =
              filter_velocity(fcfg[i], u[i].v, rec.rel_hat[i].head<2>(), min_range[i], position_covariance(i));
          u[i].v = fo.v;
          rec.active[i] = fo.active;
          rec.infeasible[i] = fo.active && !fo.feasible;
          rec.constraint_value[i] = fo.constraint_value;
          rec.hypotheses[i] = 1;
          hyps[0].p_hat = rec.rel_hat[i].head<2>();
        }
        // Thm 6 bookkeeping at the TRUE p (docs/trust.md): the true constraint and the event C̄₁.
        const ConditionParams<double>& c = fcfg[i].params;
        const Vec2 p_true = rec.rel_true[i].head<2>();
        rec.true_constraint_value[i] = -cor1_halfplane<double>(p_true, c).slack(u[i].v);
        double c1 = std::numeric_limits<double>::infinity();
        for (int k = 0; k < nh; ++k) {
          ConditionParams<double> ce = c;
          ce.gamma = (p_true - hyps[static_cast<std::size_t>(k)].p_hat).norm();
          c1 = std::min(c1, -prop2_halfplane<double>(hyps[static_cast<std::size_t>(k)].p_hat, ce).slack(u[i].v));
        }
        rec.c1_value[i] = c1;
        if (decentralized && rec.active[i]) {
          // E Γ₁ at m1 = √(κ tr P), m2 = κ tr P is A κ + B √κ (A, B its m2 and m1 parts); C is Γ₁ at the actual ‖e‖.
          const double tr = std::max(rec.trace_Ppp[i], 0.0);
          s.moments.n += 1;
          s.moments.A += thm6_expected_gamma1(0.0, tr, c);
          s.moments.B += thm6_expected_gamma1(std::sqrt(tr), 0.0, c);
          s.moments.C += thm6_gamma1(rec.pos_error[i], c);
          if (!rec.infeasible[i]) {
            ++s.checked_steps;
            s.true_violation_steps += rec.true_constraint_value[i] > 0.0 ? 1 : 0;
            s.c1_violation_steps += rec.c1_value[i] > 0.0 ? 1 : 0;
          }
        }
      }
    }
    for (int i = 0; i < 2; ++i) {
      rec.v[i] = u[i].v;
      rec.omega[i] = u[i].omega;
      s.active_steps += rec.active[i] ? 1 : 0;
      s.infeasible_steps += rec.infeasible[i] ? 1 : 0;
    }

    // Plant: exact ZOH integration of the true (disturbed) body twist (§4.4.3).
    const double dist = sc.disturbance.amplitude * std::sin(sc.disturbance.frequency * k * Ts);
    for (int i = 0; i < 2; ++i) {
      Twist2 u_true = u[i];
      u_true.v += Vec2(dist, dist);
      pose[i] = integrate_pose(pose[i], u_true, Ts);
    }

    // Measured velocities ũ_i = u_i + w_i, shared between the robots; EKF predictions.
    std::array<Twist2, 2> u_meas = u;
    for (auto& um : u_meas) {
      um.v.x() += sc.noise.velocity_linear.sample(rng);
      um.v.y() += sc.noise.velocity_linear.sample(rng);
      um.omega += sc.noise.velocity_angular.sample(rng);
    }
    rec.u_meas = u_meas;
    if (sink) sink->step(rec, false);
    if (twin_estimate) {
      bank[0]->predict(u_meas[0], u_meas[1], Ts);
      bank[1]->predict(u_meas[1], u_meas[0], Ts);
    } else if (!offset_estimate) {
      ekf[0].predict(u_meas[0], u_meas[1], Ts);
      ekf[1].predict(u_meas[1], u_meas[0], Ts);
    }
  }

  s.steps = n_steps;
  const std::array<Pose2, 2>& final_pose = pose;  // the loop stops before moving past step n_steps
  bool reached = true;
  for (int i = 0; i < 2; ++i) {
    Vec2 target = sc.tasks[i].goal.p;
    if (sc.controller.kind == ControllerKind::circle) {
      Vec2 vr;
      circle_reference(sc.controller, sc.tasks[i], n_steps * Ts, target, vr);
    }
    s.final_goal_error[i] = (final_pose[i].p - target).norm();
    reached = reached && s.final_goal_error[i] <= sc.goal_tolerance;
    EstimationStats& es = s.estimation[i];
    es.mean = err[i].mean();
    es.rms = err[i].rms();
    es.max = err[i].max();
    es.p95 = errors[i].quantile(0.95);
    es.heading_rms = head[i].rms();
    es.nees_mean = nees[i].mean();
    if (near_errors[i].count() > 0) {
      es.near_max = near_errors[i].max();
      es.near_p95 = near_errors[i].quantile(0.95);
    }
  }
  s.reached_goal = reached;
  return res;
}

RunResult simulate_run(const Scenario& sc, std::uint64_t seed, bool record) {
  struct Collector final : StepSink {
    std::vector<StepRecord> steps;
    void step(const StepRecord& rec, bool) override { steps.push_back(rec); }
  } collector;
  if (!record) return simulate_run(sc, seed, static_cast<StepSink*>(nullptr));
  collector.steps.reserve(static_cast<std::size_t>(std::llround(sc.duration / sc.estimator.Ts)) + 1);
  RunResult r = simulate_run(sc, seed, &collector);
  r.steps = std::move(collector.steps);
  return r;
}

namespace {

/// A finished run waiting to be folded: its result and, per robot, its NEES at every step.
struct FinishedRun {
  RunResult result;
  std::array<std::vector<double>, 2> nees;
};

/// Keeps each step's NEES for the campaign's per-step ANEES and passes the step on.
class NeesRecorder final : public StepSink {
 public:
  NeesRecorder(StepSink* next, std::array<std::vector<double>, 2>* nees) : next_(next), nees_(nees) {}
  void begin(const std::array<RelState, 2>& x0) override {
    if (next_) next_->begin(x0);
  }
  void step(const StepRecord& rec, bool final) override {
    if (nees_)
      for (int i = 0; i < 2; ++i) (*nees_)[static_cast<std::size_t>(i)].push_back(rec.nees[static_cast<std::size_t>(i)]);
    if (next_) next_->step(rec, final);
  }

 private:
  StepSink* next_;
  std::array<std::vector<double>, 2>* nees_;
};

/// The campaign's totals, folded one run at a time in run order (the floating-point sums then do not
/// depend on which thread finished first).
class CampaignFold {
 public:
  CampaignFold(const Scenario& sc, int runs) : runs_(runs), with_nees_(sc.estimator.kind != EstimatorKind::offset) {
    CampaignSummary& t = out_.totals;
    t.runs = runs;
    t.min_distance = std::numeric_limits<double>::infinity();
    t.nominal_violation_rate = 0.5 * sc.params.eta;
  }
  bool with_nees() const { return with_nees_; }

  void add(const FinishedRun& f) {
    const RunSummary& s = f.result.summary;
    CampaignSummary& t = out_.totals;
    t.runs_with_collision += s.collision_steps > 0 ? 1 : 0;
    t.collision_steps += s.collision_steps;
    t.runs_with_infeasible += s.infeasible_steps > 0 ? 1 : 0;
    t.infeasible_steps += s.infeasible_steps;
    t.runs_reached_goal += s.reached_goal ? 1 : 0;
    t.min_distance = std::min(t.min_distance, s.min_distance);
    t.mean_min_distance += s.min_distance / runs_;
    for (const auto& e : s.estimation) {
      t.max_pos_error = std::max(t.max_pos_error, e.max);
      t.max_near_pos_error = std::max(t.max_near_pos_error, e.near_max);
      t.mean_p95_pos_error += e.p95 / (2.0 * runs_);
      t.mean_nees += e.nees_mean / (2.0 * runs_);
    }
    const int wrong = s.wrong_basin_steps[0] + s.wrong_basin_steps[1];
    t.runs_with_wrong_basin += wrong > 0 ? 1 : 0;
    t.wrong_basin_steps += wrong;
    t.wrong_basin_near_steps += s.wrong_basin_near_steps[0] + s.wrong_basin_near_steps[1];
    t.unresolved_steps += s.unresolved_steps;
    t.twin_switches += s.twin_switches;
    t.twin_reseeds += s.twin_reseeds;
    t.checked_steps += s.checked_steps;
    t.true_violation_steps += s.true_violation_steps;
    t.c1_violation_steps += s.c1_violation_steps;
    t.moments += s.moments;
    if (!with_nees_) return;
    // NEES over the campaign: per step, the sum over runs and both robots; all values for the mean
    // and the median.
    if (out_.anees.empty()) out_.anees.assign(f.nees[0].size(), 0.0);
    for (const auto& series : f.nees)
      for (std::size_t k = 0; k < out_.anees.size() && k < series.size(); ++k) {
        out_.anees[k] += series[k];
        all_nees_.add(series[k]);
        median_.add(series[k]);
      }
  }

  CampaignResult finish() {
    if (with_nees_ && runs_ > 0) {
      const int samples = 2 * runs_;
      for (double& a : out_.anees) a /= samples;
      out_.totals.nees = nees_consistency(out_.anees, all_nees_.count() > 0 ? all_nees_.mean() : 0.0,
                                          median_.count() > 0 ? median_.quantile(0.5) : 0.0, 3, samples);
    }
    return std::move(out_);
  }

 private:
  int runs_;
  bool with_nees_;
  CampaignResult out_;
  RunningStats all_nees_;
  QuantileSketch median_;
};

}  // namespace

CampaignResult run_campaign(const Scenario& sc, const CampaignOptions& opt) {
  int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, std::max(opt.runs, 1));
  const int window = opt.reorder_window > 0 ? opt.reorder_window : 4 * threads;
  CampaignFold fold(sc, opt.runs);

  std::mutex mu;
  std::condition_variable cv;
  int next = 0, folded = 0, done = 0;
  std::map<int, FinishedRun> ready;  // finished, waiting for a predecessor (at most `window`)
  std::exception_ptr failure;
  auto worker = [&] {
    for (;;) {
      int k = 0;
      {
        std::unique_lock<std::mutex> lock(mu);
        if (failure || next >= opt.runs) return;
        k = next++;
        cv.wait(lock, [&] { return failure || k < folded + window; });
        if (failure) return;
      }
      try {
        FinishedRun f;
        std::unique_ptr<StepSink> user = opt.step_sink ? opt.step_sink(k) : nullptr;
        NeesRecorder sink(user.get(), fold.with_nees() ? &f.nees : nullptr);
        f.result = simulate_run(sc, run_seed(opt.seed, static_cast<std::uint64_t>(k)), &sink);
        user.reset();  // a sink finishes its output when destroyed
        const std::lock_guard<std::mutex> lock(mu);
        ++done;
        if (opt.progress) opt.progress(done, opt.runs);
        ready.emplace(k, std::move(f));
        for (auto it = ready.find(folded); it != ready.end(); it = ready.find(folded)) {
          fold.add(it->second);
          if (opt.on_run) opt.on_run(folded, it->second.result);
          ready.erase(it);
          ++folded;
        }
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mu);
        if (!failure) failure = std::current_exception();
      }
      cv.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
  return fold.finish();
}

double calibrated_moment_inflation(const MomentSums& s) {
  if (s.n == 0 || !(s.A > 0.0)) return 1.0;
  const double root = (-s.B + std::sqrt(s.B * s.B + 4.0 * s.A * s.C)) / (2.0 * s.A);
  return std::max(1.0, root * root);
}

}  // namespace relsafe
