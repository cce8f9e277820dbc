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

#include "relsafe/core/contracts.hpp"
#include "relsafe/core/mirror_twin.hpp"
#include "relsafe/core/safety_qp.hpp"
#include "relsafe/core/twin_ekf.hpp"
#include "relsafe/core/unicycle.hpp"
#include "relsafe/sim/between_samples.hpp"
#include "relsafe/sim/neighbour_grid.hpp"
#include "relsafe/sim/robot_workers.hpp"

namespace relsafe {

ConditionParams<double> condition_params_at(const Scenario& sc, int robot, double t) {
  ConditionParams<double> c = sc.params.condition_params(parameter_role(robot));
  if (sc.filter.sampled_data) c.alpha = sampled_data_alpha(c.alpha, sc.estimator.Ts);
  if (sc.filter.iss_decay > 0.0) {
    c.M = sc.params.iss_M * std::exp(-sc.filter.iss_decay * t);
    c.Mdot = -sc.filter.iss_decay * c.M;
  }
  return c;
}

namespace {

// ---------------------------------------------------------------------------------------------------
// Estimators: one small interface over the EKF, the offset estimate and the twin-aware bank.

/// Robot i's relative estimator of one neighbour j, with the tags it ranges with.
class PairEstimator {
 public:
  explicit PairEstimator(const TagLayout& layout) : layout_(layout), twin_(twin_structure(layout)) {}
  virtual ~PairEstimator() = default;
  PairEstimator(const PairEstimator&) = delete;
  PairEstimator& operator=(const PairEstimator&) = delete;

  /// The step's measured ranges (layout order); `truth` is used by the offset estimate only.
  /// Returns the twin bank's update info (zero for the others).
  virtual TwinUpdateInfo update(const RangeVector& d, const RelState& truth) = 0;
  virtual void predict(const StepTwist& self_meas, const StepTwist& other_meas, double Ts) = 0;
  virtual const RelState& state() const = 0;
  virtual Mat2 position_covariance() const = 0;
  virtual double nees(const RelState& truth) const = 0;
  virtual bool has_covariance() const { return true; }
  /// The estimates a condition may be enforced at (several for the bank) and their weights; returns how many.
  virtual int hypotheses(std::array<HypothesisEstimate, kMaxFilterHypotheses>& out) const {
    out[0] = {state().head<2>(), position_covariance(), 1.0};
    return 1;
  }
  /// Weight of the hypotheses in the basin of the truth (docs/trust.md); `basin` is the truth's test and
  /// `estimate_wrong` its answer for state() (the caller has it): one estimate weighs 1 or 0.
  virtual double truth_basin_weight(const BasinTest& /*basin*/, bool estimate_wrong) const {
    return estimate_wrong ? 0.0 : 1.0;
  }
  const TagLayout& layout() const { return layout_; }
  const TwinStructure& twin() const { return twin_; }
  /// R(ψ_ij) of the true relative heading, kept with the pair's estimator by the simulator (the truth's
  /// ranges and twin): a pair whose relative heading does not change takes no sincos.
  RotationMemo true_rotation;

 private:
  TagLayout layout_;
  TwinStructure twin_;
};

class EkfEstimator final : public PairEstimator {
 public:
  EkfEstimator(const TagLayout& layout, const Scenario& sc, const EkfConfig& cfg, const RelState& x0)
      : PairEstimator(layout), ekf_(layout, cfg, x0, sc.estimator.P0) {}
  TwinUpdateInfo update(const RangeVector& d, const RelState&) override {
    ekf_.update(d);
    return {};
  }
  void predict(const StepTwist& a, const StepTwist& b, double Ts) override { ekf_.predict(a, b, Ts); }
  const RelState& state() const override { return ekf_.state(); }
  Mat2 position_covariance() const override { return ekf_.position_covariance(); }
  double nees(const RelState& truth) const override { return ekf_.nees(truth); }

 private:
  RelativeEkf ekf_;
};

/// p̂ = p − e with e fixed in robot i's frame (§4.3 convention e = p − p̂); heading known; no covariance.
class OffsetEstimator final : public PairEstimator {
 public:
  OffsetEstimator(const TagLayout& layout, const Vec2& error) : PairEstimator(layout), error_(error) {}
  TwinUpdateInfo update(const RangeVector&, const RelState& truth) override {
    x_ = truth;
    x_.head<2>() -= error_;
    return {};
  }
  void predict(const StepTwist&, const StepTwist&, double) override {}
  const RelState& state() const override { return x_; }
  Mat2 position_covariance() const override { return Mat2::Zero(); }
  double nees(const RelState&) const override { return 0.0; }
  bool has_covariance() const override { return false; }

 private:
  Vec2 error_;
  RelState x_ = RelState::Zero();
};

class TwinBankEstimator final : public PairEstimator {
 public:
  TwinBankEstimator(const TagLayout& layout, const Scenario& sc, const EkfConfig& cfg, const RelState& x0)
      : PairEstimator(layout), bank_(layout, cfg, sc.estimator.twin, x0, sc.estimator.P0) {}
  TwinUpdateInfo update(const RangeVector& d, const RelState&) override { return bank_.update(d); }
  void predict(const StepTwist& a, const StepTwist& b, double Ts) override { bank_.predict(a, b, Ts); }
  const RelState& state() const override { return bank_.state(); }
  Mat2 position_covariance() const override { return bank_.position_covariance(); }
  double nees(const RelState& truth) const override { return bank_.nees(truth); }
  int hypotheses(std::array<HypothesisEstimate, kMaxFilterHypotheses>& out) const override {
    const int n = std::min(bank_.hypothesis_count(), kMaxFilterHypotheses);
    for (int h = 0; h < n; ++h)
      out[static_cast<std::size_t>(h)] = {bank_.hypothesis(h).state().head<2>(),
                                          bank_.hypothesis(h).position_covariance(), bank_.constraint_weight(h)};
    return n;
  }
  double truth_basin_weight(const BasinTest& basin, bool) const override {
    double w_true = 0.0;
    for (int h = 0; h < bank_.hypothesis_count(); ++h)
      if (!basin.wrong(bank_.hypothesis(h).state().head<2>())) w_true += bank_.weight(h);
    return w_true;
  }

 private:
  TwinEkf bank_;
};

/// The draws of one prior from the run's stream: three normals for estimator.init sampled and twin, none else.
Vec3 prior_draws(const Scenario& sc, Rng& rng) {
  if (sc.estimator.init != InitialEstimate::sampled && sc.estimator.init != InitialEstimate::twin) return Vec3::Zero();
  // One draw per statement: a constructor's arguments are evaluated in an unspecified order (GCC: right to
  // left, Clang: left to right). The order is the one GCC gave, so that every recorded result stays.
  Vec3 z;
  z(2) = rng.normal();
  z(1) = rng.normal();
  z(0) = rng.normal();
  return z;
}

/// x̂_{0/−1} as estimator.init prescribes, from its draws z (prior_draws).
RelState initial_estimate(const Scenario& sc, const RelState& truth, const Vec3& z, const TwinStructure& ts) {
  switch (sc.estimator.init) {
    case InitialEstimate::truth: return truth;
    case InitialEstimate::scaled: return sc.estimator.init_scale * truth;
    case InitialEstimate::sampled:
    case InitialEstimate::twin: break;
  }
  const Mat3 L = sc.estimator.P0.llt().matrixL();
  RelState x = truth + L * z;
  // A planted wrong-basin start: the mirror twin of the draw (the loader checked that the twin exists).
  if (sc.estimator.init == InitialEstimate::twin && ts.exists()) return mirror_twin(x, ts);
  return x;
}

/// The one place an estimator is made: robot i's of neighbour j, its prior from the draws z (prior_draws).
std::unique_ptr<PairEstimator> make_estimator(const Scenario& sc, int i, int j, const RelState& truth, const Vec3& z,
                                              RelState& prior) {
  const TagLayout layout = pair_layout(sc, i, j);
  prior = initial_estimate(sc, truth, z, twin_structure(layout));
  // The scenario's estimator is written in the view of a robot carrying `tags1` (robots 1, 3, …); a robot
  // carrying `tags2` runs its swap (densities, per-pair vectors), as robot 2 does in the two-robot case.
  const EkfConfig cfg = i % 2 == 0 ? sc.estimator.ekf : sc.estimator.ekf.swapped(pair_layout(sc, j, i));
  switch (sc.estimator.kind) {
    case EstimatorKind::offset:
      return std::make_unique<OffsetEstimator>(layout, sc.estimator.offset_error[static_cast<std::size_t>(i)]);
    case EstimatorKind::twin_ekf: return std::make_unique<TwinBankEstimator>(layout, sc, cfg, prior);
    case EstimatorKind::ekf: break;
  }
  return std::make_unique<EkfEstimator>(layout, sc, cfg, prior);
}

// ---------------------------------------------------------------------------------------------------
// The run.

/// Robot i's view of neighbour j in this step.
struct PairView {
  int j = 0;
  RelState rel_true = RelState::Zero();
  RelState rel_hat = RelState::Zero();
  double distance = 0.0;  ///< true centre distance
  double pos_error = 0.0, nees = 0.0, trace_Ppp = 0.0, min_range = 0.0;
  double share = 0.0;  ///< w_ij of robot i's condition (pair_share), set by filter()
  bool wrong_basin = false;
  double truth_basin_weight = 1.0;
  std::size_t noise_at = 0;  ///< first of its range noises among its robot's in the step's buffer
  int num_ranges = 0;
};

/// Everything a robot carries from step to step and through one step (storage reserved once), in three
/// groups of cache lines: what the other robots' threads read in phase A, what the serial parts read and
/// write between the phases, and the rest, its own thread's alone; no line is shared with another robot.
struct alignas(64) Robot {
  // Read by the others in phase A (the every-pair metrics, their predictions), written by move().
  Pose2 pose{};
  RobotModel model{};
  Pose2 pose_at_sample{};  ///< the pose at the start of the last held step, and its true (disturbed) twist
  Twist2 u_held{};
  StepTwist u_meas{};  ///< ũ_i = u_i + w_i shared with the neighbours, and its step_twist for their predictions

  // Read by the serial parts: the step's outcomes folded into the summary, and the lists they go through.
  alignas(64) RobotStep out{};
  int hypotheses = 1;
  double true_constraint_value = 0.0, c1_value = 0.0;
  bool checked = false, true_violation = false, c1_violation = false, unresolved = false, below_set = false;
  bool over_capacity = false;
  bool any_wrong_basin = false;
  MomentSums moments{};
  int twin_switches = 0, twin_reseeds = 0;
  int range_count = 0;              ///< the ranges of all its pairs this step
  std::vector<int> entered;         ///< the pairs (indices into `pairs`) that came in range this step
  std::vector<Vec3> entered_draws;  ///< their priors' draws (draw_priors)
  // Its row of the every-pair metrics (pair_row), folded by fold_observation().
  double row_min = 0.0;  ///< the smallest centre distance of the row and the first pair (i < j) at it (−1: none)
  std::array<int, 2> row_closest{-1, -1};
  int row_colliding = 0;
  double row_min_between = 0.0;  ///< the smallest distance between the samples of the held step that ended
  bool row_turned = false, row_colliding_between = false;

  // Its own thread's alone.
  alignas(64) FilterConfig cfg{};
  std::vector<PairView> pairs;               ///< neighbours within the sensing range, by index
  std::vector<NeighbourEstimate> filter_in;  ///< one per hypothesis of each neighbour
  std::vector<HalfPlane<double>> halfplanes;
  std::vector<int> filter_pair;                                               ///< the pair of each filter_in entry
  std::array<HypothesisEstimate, kMaxFilterHypotheses> hypothesis_scratch{};  ///< filter(): one neighbour's
  std::array<int, kMaxFilterHypotheses> selected_scratch{};
  std::array<double, kMaxRanges> ranges_first{};  ///< the measured ranges of pairs[0] (the two-robot file)
  Twist2 u{};
  // Run statistics (bounded memory, statistics.hpp).
  QuantileSketch errors, near_errors;
  RunningStats err, head, nees;
  double progress_ref = std::numeric_limits<double>::infinity();  ///< goal error at the last progress
  double progress_time = 0.0;
  std::vector<int> tracked;       ///< the neighbours it has an estimator of, in increasing index order
  std::vector<int> in_range;      ///< the neighbour search's result (scratch)
  RotationMemo heading_rotation;  ///< R(ψ_i) for locate(): no sincos while the robot does not turn
  int wrong_basin_steps = 0, wrong_basin_near_steps = 0;  ///< copied into the summary by finish()
};

class SwarmRun {
 public:
  SwarmRun(const Scenario& sc, std::uint64_t seed, StepSink* sink, int threads)
      : sc_(sc), ps_(sc.params), rng_(seed), sink_(sink), swarm_steps_(sink && sink->wants_swarm_steps()),
        n_(robot_count(sc)), workers_(threads, n_), Ts_(sc.estimator.Ts),
        n_steps_(static_cast<int>(std::llround(sc.duration / Ts_))),
        decentralized_(sc.filter.family != Family::none && sc.filter.family != Family::centralized),
        finite_range_(std::isfinite(sc.swarm.sensing_range)),
        exact_prediction_(sc.estimator.kind != EstimatorKind::offset &&
                          sc.estimator.ekf.prediction == EkfPrediction::exact_se2),
        continuous_noise_(exact_prediction_ && sc.estimator.ekf.process_noise == ProcessNoise::continuous) {
    const auto N = static_cast<std::size_t>(n_);
    robots_.resize(N);
    est_.resize(N * N);
    priors_.assign(N * N, RelState::Zero());
    pair_min_.assign(N * (N / 2), std::numeric_limits<double>::infinity());  // N rows of ⌊N/2⌋ slots
    pair_distance_.assign(pair_min_.size(), 0.0);
    pair_collided_.assign(pair_min_.size(), 0);
    robot_steps_.resize(N);
    positions_.resize(N);
    Rt_.resize(N);
    noise_at_.resize(N);
    fb_noise_.assign(N, Vec2::Zero());
    offset_.resize(N);
    velocity_noise_.assign(N, Vec3::Zero());
    for (std::size_t i = 0; i < N; ++i) {
      Robot& r = robots_[i];
      r.pose = sc.start[i];
      r.model = robot_model(sc, static_cast<int>(i));
      offset_[i] = r.model.offset;
      r.pairs.reserve(N - 1);
      r.tracked.reserve(N - 1);
      r.entered.reserve(N - 1);
      r.entered_draws.reserve(N - 1);
      r.in_range.reserve(N - 1);
      r.filter_in.reserve((N - 1) * kMaxFilterHypotheses);
      r.halfplanes.reserve((N - 1) * kMaxFilterHypotheses);
      r.filter_pair.reserve((N - 1) * kMaxFilterHypotheses);
      r.cfg.family = sc.filter.family;
      r.cfg.activation_range = sc.filter.activation_range;
      r.cfg.moments_from_estimator = sc.estimator.kind != EstimatorKind::offset;  // else Thm 6 uses the set's moments
      r.cfg.moment_inflation = sc.filter.moment_inflation;
      r.cfg.params = condition_params_at(sc, static_cast<int>(i), 0.0);  // filter(): again each step if they decay
      r.cfg.box =
          r.model.kind == RobotModelKind::unicycle ? unicycle_velocity_box(ps_.limits, r.model.offset) : ps_.limits.v;
    }
    for (auto& r : robots_) {  // start jitter: x then y of each robot in order
      r.pose.p.x() += rng_.uniform(-sc.start_jitter, sc.start_jitter);
      r.pose.p.y() += rng_.uniform(-sc.start_jitter, sc.start_jitter);
    }
    for (int i = 0; i < n_; ++i) locate(i);
    RunSummary& s = res_.summary;
    s.seed = seed;
    s.robots = n_;
    s.min_distance = std::numeric_limits<double>::infinity();
    s.min_distance_between_samples = std::numeric_limits<double>::infinity();
    s.final_goal_error.assign(N, 0.0);
    s.estimation.assign(N, EstimationStats{});
    s.wrong_basin_steps.assign(N, 0);
    s.wrong_basin_near_steps.assign(N, 0);
    s.deadlock_time.assign(N, -1.0);
  }

  /// Two phases a step on the workers, each robot's work in them touching only its own state: (A) the
  /// held step's predictions, then the neighbours and the true relative states; (B) the estimators'
  /// updates, the step's statistics, the nominal control, the filter and the plant. The random draws
  /// stay serial between them, in the order of one stream (priors, ranges, feedback noise, then the
  /// measured velocities), so the threads change no bit. The serial parts are kept out of line
  /// ([[gnu::noinline]]) so that a profile names them.
  RunResult run() {
    for (int k = 0; k <= n_steps_; ++k) {
      t_ = k * Ts_;
      const bool last = k == n_steps_;
      // The threads' blocks, by each robot's work: its estimators (last step's neighbours) and its row.
      workers_->assign(
          [&](int i) { return 1 + static_cast<std::int64_t>(robots_[static_cast<std::size_t>(i)].pairs.size()); });
      find_neighbours(k > 0);
      draw_noise(!last);
      const double dist =  // no sine for the scenarios without a disturbance
          sc_.disturbance.amplitude == 0.0 ? 0.0
                                           : sc_.disturbance.amplitude * std::sin(sc_.disturbance.frequency * k * Ts_);
      if (sc_.filter.family == Family::centralized && !last) {  // Thm 4 (two robots): one QP over both
        workers_->for_each([&](int i) {
          update_estimators(i);
          observe(i);
          nominal(i);
        });
        centralized_filter();
        workers_->for_each([&](int i) { move(i, dist); });
      } else {
        workers_->for_each([&](int i) { step_robot(i, last, dist); });
      }
      begin();
      fold_observation();
      if (last) {
        emit(true);
        break;
      }
      fold_control();
      emit(false);
    }
    finish();
    return std::move(res_);
  }

 private:
  /// Robot i's part of phase B (out of line, as the serial parts: a profile tells them apart).
  [[gnu::noinline]] void step_robot(int i, bool last, double dist) {
    update_estimators(i);
    observe(i);
    if (last) return;
    nominal(i);
    filter(i);
    move(i, dist);
  }

  /// The true centre distance of robots i and j, evaluated in the lower index's frame as relative_state
  /// does (so that both robots of a pair, and every metric, see the same bits).
  double centre_distance(int i, int j) const {
    if (i > j) std::swap(i, j);
    return (Rt_[static_cast<std::size_t>(i)] *
            (robots_[static_cast<std::size_t>(j)].pose.p - robots_[static_cast<std::size_t>(i)].pose.p))
        .norm();
  }
  PairEstimator* estimator(int i, int j) const {
    return est_[static_cast<std::size_t>(i) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(j)].get();
  }
  /// Robot i's goal position at time t (for circle tracking, its reference point then).
  Vec2 goal_at(std::size_t i, double t) const {
    Vec2 target = sc_.tasks[i].goal.p;
    if (sc_.controller.kind == ControllerKind::circle) {
      Vec2 vr;
      circle_reference(sc_.controller, sc_.tasks[i], t, target, vr);
    }
    return target;
  }
  /// The point the controller and the filter steer (the offset point of a unicycle) and its goal error.
  Vec2 controlled_point(const Robot& r) const {
    return r.model.kind == RobotModelKind::unicycle ? offset_point(r.pose, r.model.offset) : r.pose.p;
  }

  /// The held step's predictions (after the first step), who is within the sensing range of whom (all the
  /// others when it is infinite), the true relative states, then the estimators of the neighbours that came
  /// in range (priors drawn in (i, j) order) — and none for those that left.
  void find_neighbours(bool predict_held_step) {
    if (finite_range_) grid_.bin(positions_, sc_.swarm.sensing_range);  // each robot queries its cells below
    workers_->for_each([&](int i) {
      if (predict_held_step) predict(i);  // over the last step's neighbours, before their list is rebuilt
      Robot& r = robots_[static_cast<std::size_t>(i)];
      r.pairs.clear();
      auto add = [&](int j) {
        PairView pv;
        pv.j = j;
        pv.rel_true =
            relative_state(r.pose, robots_[static_cast<std::size_t>(j)].pose, Rt_[static_cast<std::size_t>(i)]);
        pv.distance = i < j ? pv.rel_true.head<2>().norm() : centre_distance(i, j);  // the same bits
        pv.noise_at = static_cast<std::size_t>(r.range_count);  // within the robot's ranges (draw_noise)
        const PairEstimator* e = estimator(i, j);  // the layout of its estimator, or of the one made for it
        pv.num_ranges = e ? e->layout().num_ranges() : pair_layout(sc_, i, j).num_ranges();
        r.range_count += pv.num_ranges;
        r.pairs.push_back(pv);
      };
      r.range_count = 0;
      if (finite_range_) {
        grid_.neighbours_of(i, r.in_range);
        for (const int j : r.in_range) add(j);
      } else {
        for (int j = 0; j < n_; ++j)
          if (j != i) add(j);
      }
      track(i);
      pair_row(i);
    });
    draw_priors();
  }

  /// Robot i drops the estimators of the neighbours that left and lists those that came in range: the
  /// merge of the sorted lists of the last step and this one.
  void track(int i) {
    Robot& r = robots_[static_cast<std::size_t>(i)];
    r.entered.clear();
    std::size_t a = 0, b = 0;  // r.tracked, r.pairs
    while (a < r.tracked.size() || b < r.pairs.size()) {
      const int j_old = a < r.tracked.size() ? r.tracked[a] : n_, j_new = b < r.pairs.size() ? r.pairs[b].j : n_;
      if (j_new < j_old) {
        r.entered.push_back(static_cast<int>(b));
        ++b;
      } else if (j_old < j_new) {
        est_[static_cast<std::size_t>(i) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(j_old)].reset();
        ++a;
      } else {
        ++a;
        ++b;
      }
    }
    r.tracked.clear();
    for (const PairView& pv : r.pairs) r.tracked.push_back(pv.j);
  }

  /// The priors' draws of the neighbours that came in range, in (i, j) order; each robot makes their
  /// estimators in phase B (make_estimators).
  [[gnu::noinline]] void draw_priors() {
    for (Robot& r : robots_) {
      r.entered_draws.resize(r.entered.size());
      for (Vec3& z : r.entered_draws) z = prior_draws(sc_, rng_);
    }
  }

  /// Robot i's estimators of the neighbours that came in range, from their drawn priors.
  void make_estimators(int i) {
    Robot& r = robots_[static_cast<std::size_t>(i)];
    for (std::size_t e = 0; e < r.entered.size(); ++e) {
      const PairView& pv = r.pairs[static_cast<std::size_t>(r.entered[e])];
      const auto at = static_cast<std::size_t>(i) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(pv.j);
      est_[at] = make_estimator(sc_, i, pv.j, pv.rel_true, r.entered_draws[e], priors_[at]);
    }
  }

  /// The two-robot sink's start, once the first estimators are made.
  void begin() {
    if (!begun_) {
      begun_ = true;
      if (n_ == 2) res_.initial_estimate = {priors_[1], priors_[2]};
      if (sink_ && n_ == 2) sink_->begin(res_.initial_estimate);
    }
  }

  /// The step's noises: the ranges' (each robot draws its own: robot by robot, neighbour by neighbour, in
  /// layout order), then, when the robots are controlled this step, the own-state feedback noise (x then y
  /// of each robot in order, §5.2) and the noise of the measured velocities (vx, vy, ω of each robot in
  /// order; move() adds it, after the control, to the velocities the neighbours' next predictions use).
  /// Nothing draws between these and the next step's priors, so that order is the one stream's.
  [[gnu::noinline]] void draw_noise(bool control) {
    std::size_t count = 0;
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      noise_at_[i] = count;
      count += static_cast<std::size_t>(robots_[i].range_count);
    }
    noise_.resize(count);
    ps_.range_noise.fill(rng_, noise_);
    if (!control) return;
    const NoiseModel feedback = sc_.noise.position_feedback, linear = sc_.noise.velocity_linear,
                     angular = sc_.noise.velocity_angular;  // local copies: not reloaded after each draw
    Rng rng = rng_;  // a local copy, kept in registers (the members' stores would reload it): copied back
    for (Vec2& w : fb_noise_) {
      w.x() = feedback.sample(rng);
      w.y() = feedback.sample(rng);
    }
    for (Vec3& w : velocity_noise_) {
      w(0) = linear.sample(rng);
      w(1) = linear.sample(rng);
      w(2) = angular.sample(rng);
    }
    rng_ = rng;
  }

  /// Robot i's ranges with their drawn noise, each of its estimators' update and the step's estimates.
  void update_estimators(int i) {
    make_estimators(i);
    Robot& r = robots_[static_cast<std::size_t>(i)];
    r.twin_switches = r.twin_reseeds = 0;
    for (std::size_t q = 0; q < r.pairs.size(); ++q) {
      PairView& pv = r.pairs[q];
      PairEstimator& e = *estimator(i, pv.j);
      const Mat2& R_rel = e.true_rotation(pv.rel_true(2));  // R_j^i, for the ranges and the twin of the truth
      RangeVector d = ranges(pv.rel_true.head<2>(), R_rel, e.layout());
      const std::size_t at = noise_at_[static_cast<std::size_t>(i)] + pv.noise_at;
      for (Eigen::Index m = 0; m < d.size(); ++m) d(m) += noise_[at + static_cast<std::size_t>(m)];
      pv.min_range = d.minCoeff();
      if (q == 0 && sink_)  // read by the two-robot record only
        for (Eigen::Index m = 0; m < d.size(); ++m) r.ranges_first[static_cast<std::size_t>(m)] = d(m);
      const TwinUpdateInfo tu = e.update(d, pv.rel_true);
      r.twin_switches += tu.switched ? 1 : 0;
      r.twin_reseeds += tu.reseeded ? 1 : 0;
      pv.rel_hat = e.state();
      pv.pos_error = (pv.rel_true.head<2>() - pv.rel_hat.head<2>()).norm();
      pv.nees = e.has_covariance() ? e.nees(pv.rel_true) : 0.0;
      pv.trace_Ppp = e.has_covariance() ? e.position_covariance().trace() : 0.0;
      // Wrong basin (docs/trust.md): the estimate nearer the twin of the truth than the truth.
      const BasinTest basin(pv.rel_true, R_rel, e.twin());
      pv.wrong_basin = basin.wrong(pv.rel_hat.head<2>());
      pv.truth_basin_weight = e.truth_basin_weight(basin, pv.wrong_basin);
    }
  }

  /// Robot i's row of the every-pair metrics (every pair, not only those within range): the pairs of i and
  /// the robots k = 1..row_length(i) ahead of it in cyclic order, so that each pair is in one row and all
  /// rows are about as long (the blocks of robots, cut by the robots' work, need no correction for a
  /// triangle). Visited in (a, b) order, a < b: the pairs that wrapped around, (j, i) for j < i, then (i, j).
  /// The row's results go to its own slots (row_slot), so two threads' rows share no cache line but at the
  /// cut between their blocks.
  void pair_row(int i) {
    Robot& row = robots_[static_cast<std::size_t>(i)];
    row.row_min = std::numeric_limits<double>::infinity();
    row.row_closest = {-1, -1};
    row.row_colliding = 0;
    row.row_min_between = std::numeric_limits<double>::infinity();
    row.row_turned = row.row_colliding_between = false;
    const int length = row_length(i);
    for (int k = n_ - i; k <= length; ++k) pair_metrics(i + k - n_, i, row_slot(i, k), row);
    for (int k = 1; k <= std::min(length, n_ - 1 - i); ++k) pair_metrics(i, i + k, row_slot(i, k), row);
  }
  /// Row i's pairs: ⌊(N − 1)/2⌋, and for an even N one more, the robot N/2 ahead, in the rows i < N/2.
  int row_length(int i) const { return (n_ - 1) / 2 + (n_ % 2 == 0 && 2 * i < n_ ? 1 : 0); }
  /// The slot of row i's pair with the robot k ahead (1 ≤ k ≤ row_length(i)): rows of ⌊N/2⌋ slots.
  std::size_t row_slot(int i, int k) const {
    return static_cast<std::size_t>(i) * static_cast<std::size_t>(n_ / 2) + static_cast<std::size_t>(k - 1);
  }

  /// The pair (a, b), a < b, into `row` and its slot: the centre distance in a's frame, as relative_state
  /// computes it, the pair's minimum and collision, and the minimum distance over the held step that ended.
  [[gnu::always_inline]] void pair_metrics(int a, int b, std::size_t slot, Robot& row) {
    const Robot& ra = robots_[static_cast<std::size_t>(a)];
    const Robot& rb = robots_[static_cast<std::size_t>(b)];
    const double d = centre_distance(a, b);
    pair_distance_[slot] = d;
    pair_min_[slot] = std::min(pair_min_[slot], d);
    // Robots of radius R − l (a unicycle's barrier radius is inflated by its offset l).
    const double contact = 2.0 * ps_.R - offset_[static_cast<std::size_t>(a)] - offset_[static_cast<std::size_t>(b)];
    if (d < contact) {
      ++row.row_colliding;
      pair_collided_[slot] = 1;
    }
    if (d < row.row_min) {  // the row's first closest pair in (a, b) order
      row.row_min = d;
      row.row_closest = {a, b};
    }
    if (t_ <= 0.0) return;
    // The minimum distance over [t − T_s, t] (exact on the chord of the relative positions when neither
    // robot turned, else less both arcs' deviation bounds).
    const double db = held_step_min_distance(ra.pose_at_sample.p, rb.pose_at_sample.p, ra.pose.p, rb.pose.p, ra.u_held,
                                             rb.u_held, Ts_);
    row.row_turned = row.row_turned || ra.u_held.omega != 0.0 || rb.u_held.omega != 0.0;
    row.row_min_between = std::min(row.row_min_between, std::max(0.0, db));
    row.row_colliding_between = row.row_colliding_between || db < contact;
  }

  /// Robot i's estimation statistics and its nearest distance.
  void observe(int i) {
    const double act = sc_.filter.activation_range;
    Robot& r = robots_[static_cast<std::size_t>(i)];
    r.out.pose = r.pose;
    r.out.goal_error = (controlled_point(r) - goal_at(static_cast<std::size_t>(i), t_)).norm();
    r.out.neighbours = static_cast<int>(r.pairs.size());
    r.out.max_pos_error = 0.0;
    r.any_wrong_basin = false;
    for (const PairView& pv : r.pairs) {
      if (pv.wrong_basin) {
        ++r.wrong_basin_steps;
        if (pv.distance < act) ++r.wrong_basin_near_steps;
        r.any_wrong_basin = true;
      }
      r.errors.add(pv.pos_error);
      if (pv.distance < act) r.near_errors.add(pv.pos_error);
      r.err.add(pv.pos_error);
      r.head.add(wrap_angle(pv.rel_true(2) - pv.rel_hat(2)));
      r.nees.add(pv.nees);
      r.out.max_pos_error = std::max(r.out.max_pos_error, pv.pos_error);
    }
    // Its pairs: in its row, and in the row of the robot k behind it when that row reaches k ahead. Only
    // the swarm steps carry it: without them the other threads' rows are not read (each such read is a
    // cache line the other core wrote in phase A).
    if (!swarm_steps_) return;
    double nearest = std::numeric_limits<double>::infinity();
    for (int k = 1; k <= row_length(i); ++k) nearest = std::min(nearest, pair_distance_[row_slot(i, k)]);
    for (int k = 1; 2 * k <= n_; ++k) {
      const int behind = i >= k ? i - k : i - k + n_;
      if (k <= row_length(behind)) nearest = std::min(nearest, pair_distance_[row_slot(behind, k)]);
    }
    r.out.nearest = nearest;
  }

  /// The step's distances and collisions: the rows of pair_row folded, the closest pair the first of the
  /// (i, j) order at the smallest distance, as a scan of every pair in that order finds it; the robots'
  /// wrong-basin and twin counts.
  [[gnu::noinline]] void fold_observation() {
    RunSummary& s = res_.summary;
    step_min_ = std::numeric_limits<double>::infinity();
    colliding_ = 0;
    bool colliding_between = false, found_closest = false;
    for (int i = 0; i < n_; ++i) {
      const Robot& r = robots_[static_cast<std::size_t>(i)];
      if (r.any_wrong_basin && s.first_wrong_basin_time < 0.0) s.first_wrong_basin_time = t_;
      s.twin_switches += r.twin_switches;
      s.twin_reseeds += r.twin_reseeds;
      colliding_ += r.row_colliding;
      if (r.row_closest[0] >= 0 &&
          (r.row_min < step_min_ || (r.row_min == step_min_ && found_closest && r.row_closest < closest_))) {
        step_min_ = r.row_min;
        closest_ = r.row_closest;
        found_closest = true;
      }
      if (t_ > 0.0) {
        if (r.row_turned) s.between_samples_exact = false;
        s.min_distance_between_samples = std::min(s.min_distance_between_samples, r.row_min_between);
        colliding_between = colliding_between || r.row_colliding_between;
      }
    }
    if (step_min_ < s.min_distance) {
      s.min_distance = step_min_;
      s.min_distance_time = t_;
    }
    if (colliding_ > 0) ++s.collision_steps;
    if (colliding_between) ++s.collision_steps_between_samples;
  }

  /// The safety filters' outcomes folded into the summary (nominal control and filter: nominal(), filter()).
  [[gnu::noinline]] void fold_control() {
    RunSummary& s = res_.summary;
    for (Robot& r : robots_) {
      s.active_steps += r.out.active ? 1 : 0;
      s.infeasible_steps += r.out.infeasible ? 1 : 0;
      s.over_capacity_steps += r.over_capacity ? 1 : 0;
      s.unresolved_steps += r.unresolved ? 1 : 0;
      s.moments_below_set_steps += r.below_set ? 1 : 0;
      if (decentralized_ && r.out.active) {
        s.moments.n += r.moments.n;
        s.moments.A += r.moments.A;
        s.moments.B += r.moments.B;
        s.moments.C += r.moments.C;
        if (r.checked) {
          ++s.checked_steps;
          s.true_violation_steps += r.true_violation ? 1 : 0;
          s.c1_violation_steps += r.c1_violation ? 1 : 0;
        }
      }
    }
  }

  void nominal(int i) {
    Robot& r = robots_[static_cast<std::size_t>(i)];
    Pose2 fb = r.pose;
    if (r.model.kind == RobotModelKind::unicycle) fb.p = offset_point(r.pose, r.model.offset);
    fb.p += fb_noise_[static_cast<std::size_t>(i)];
    // Flocking (two robots) follows the estimate of the other robot; the others do not use it.
    const RelState& other = r.pairs.empty() ? kNoEstimate : r.pairs.front().rel_hat;
    r.u = nominal_control(sc_.controller, sc_.tasks[static_cast<std::size_t>(i)], t_, fb,
                          Rt_[static_cast<std::size_t>(i)], other, ps_.limits);  // fb.psi = ψ_i: locate()'s R(ψ_i)ᵀ
    r.out.v_ref = r.u.v;
  }

  /// One QP over U_ad with one half-plane per hypothesis of each neighbour (filter_velocity_neighbours),
  /// at the neighbours' offset points for unicycles; the Thm 6 bookkeeping at the true positions.
  void filter(int i) {
    Robot& r = robots_[static_cast<std::size_t>(i)];
    if (sc_.filter.iss_decay > 0.0) r.cfg.params = condition_params_at(sc_, i, t_);  // else constant (constructor)
    r.filter_in.clear();
    r.filter_pair.clear();
    r.unresolved = r.below_set = r.checked = r.true_violation = r.c1_violation = r.over_capacity = false;
    r.moments = {};
    r.hypotheses = 0;
    const double l_i = r.model.offset;
    auto& hyps = r.hypothesis_scratch;  // entries [0, nh) written by hypotheses() before they are read
    auto& sel = r.selected_scratch;
    for (std::size_t q = 0; q < r.pairs.size(); ++q) {
      PairView& pv = r.pairs[q];
      const double l_j = offset_[static_cast<std::size_t>(pv.j)];
      const PairEstimator& e = *estimator(i, pv.j);
      const int nh = e.hypotheses(hyps);
      const int ns = nh == 1 ? (sel[0] = 0, 1)
                             : select_filter_hypotheses(
                                   std::span<const HypothesisEstimate>(hyps.data(), static_cast<std::size_t>(nh)),
                                   sc_.estimator.twin.constraint_weight, sel);
      const double share = pv.share = pair_share(sc_, i, pv.j);
      for (int h = 0; h < ns; ++h) {
        const HypothesisEstimate& he = hyps[static_cast<std::size_t>(sel[static_cast<std::size_t>(h)])];
        RelState x = pv.rel_hat;
        x.head<2>() = he.p_hat;
        const Vec2 p_hat = l_i == 0.0 && l_j == 0.0 ? he.p_hat : offset_relative_position(x, l_i, l_j);
        r.filter_in.push_back({p_hat, he.P_pp, share, pv.min_range});
        r.filter_pair.push_back(static_cast<int>(q));
      }
      r.hypotheses += ns;
    }
    r.halfplanes.resize(r.filter_in.size());
    const NeighbourFilterOutput fo = filter_velocity_neighbours(r.cfg, r.u.v, r.filter_in, r.halfplanes);
    r.u.v = fo.v;
    r.out.active = fo.active;
    r.out.infeasible = fo.active && !fo.feasible;
    r.over_capacity = fo.status == QpStatus::over_capacity;
    r.out.enforced = fo.enforced;
    r.unresolved = fo.active && r.hypotheses > static_cast<int>(r.pairs.size());
    double cv = 0.0;  // every listed half-plane at the applied v (the two-robot filter's constraint_value)
    for (std::size_t k = 0; k < r.halfplanes.size(); ++k)
      cv = k == 0 ? -r.halfplanes[0].slack(fo.v) : std::max(cv, -r.halfplanes[k].slack(fo.v));
    r.out.constraint_value = cv;

    // Thm 6 bookkeeping at the TRUE p (docs/trust.md): the true constraint and the event C̄₁, for each
    // neighbour the worst over the robots, the best over its hypotheses.
    double true_all = -std::numeric_limits<double>::infinity(), true_enf = true_all;
    double c1_all = -std::numeric_limits<double>::infinity(), c1_enf = c1_all;
    const ErrorMoments set_moments{ps_.m1, ps_.m2};
    for (std::size_t k = 0, q = 0; q < r.pairs.size(); ++q) {
      const PairView& pv = r.pairs[q];
      const double l_j = offset_[static_cast<std::size_t>(pv.j)];
      ConditionParams<double> c = r.cfg.params;
      c.w = pv.share;
      const Vec2 p_true =
          l_i == 0.0 && l_j == 0.0 ? Vec2(pv.rel_true.head<2>()) : offset_relative_position(pv.rel_true, l_i, l_j);
      const double tv = -cor1_halfplane<double>(p_true, c).slack(fo.v);
      double c1 = std::numeric_limits<double>::infinity();
      const bool enforced = filter_enforces(r.cfg, pv.min_range);
      for (; k < r.filter_in.size() && r.filter_pair[k] == static_cast<int>(q); ++k) {
        ConditionParams<double> ce = c;
        ce.gamma = (p_true - r.filter_in[k].p_hat).norm();
        c1 = std::min(c1, -prop2_halfplane<double>(r.filter_in[k].p_hat, ce).slack(fo.v));
        if (enforced && r.cfg.family == Family::thm6 && r.cfg.moments_from_estimator) {
          const ErrorMoments m = moments_from_covariance(r.cfg.moment_inflation * r.filter_in[k].P_pp);
          r.below_set = r.below_set || m.m1 < set_moments.m1 || m.m2 < set_moments.m2;
        }
      }
      true_all = std::max(true_all, tv);
      c1_all = std::max(c1_all, c1);
      if (enforced) {
        true_enf = std::max(true_enf, tv);
        c1_enf = std::max(c1_enf, c1);
        // E Γ₁ at m1 = √(κ tr P), m2 = κ tr P is A κ + B √κ (A, B its m2 and m1 parts); C is Γ₁ at the actual ‖e‖.
        const double tr = std::max(pv.trace_Ppp, 0.0);
        r.moments.n += 1;
        r.moments.A += thm6_expected_gamma1(0.0, tr, c);
        r.moments.B += thm6_expected_gamma1(std::sqrt(tr), 0.0, c);
        r.moments.C += thm6_gamma1(pv.pos_error, c);
      }
    }
    r.true_constraint_value = r.pairs.empty() ? 0.0 : true_all;
    r.c1_value = r.pairs.empty() ? 0.0 : c1_all;
    r.checked = decentralized_ && r.out.active && !r.out.infeasible;
    r.true_violation = r.checked && true_enf > 0.0;
    r.c1_violation = r.checked && c1_enf > 0.0;
    if (r.model.kind == RobotModelKind::unicycle) {  // (v, ω) that realise the filtered offset-point velocity
      const UnicycleInput ui = body_si_to_uni(fo.v, r.model.offset);
      r.u = ui.twist();
    }
  }

  /// Thm 4's centralized reference (two robots): one QP over both robots' inputs at the true state.
  void centralized_filter() {
    Robot& a = robots_[0];
    Robot& b = robots_[1];
    const HalfPlane4<double> hp =
        centralized_halfplane<double>(a.pairs[0].rel_true.head<2>(), b.pairs[0].rel_true.head<2>(), ps_.R, ps_.alpha);
    Eigen::Vector4d vr, lo, hi;
    vr << a.u.v, b.u.v;
    lo << ps_.limits.v.lo, ps_.limits.v.lo;
    hi << ps_.limits.v.hi, ps_.limits.v.hi;
    const bool active = std::min(a.pairs[0].min_range, b.pairs[0].min_range) < sc_.filter.activation_range;
    Eigen::Vector4d v = vr.cwiseMax(lo).cwiseMin(hi);
    bool feasible = true;
    if (active) {
      const QpResult<4> qp = solve_box_halfplane_qp<4>(vr, hp.a, hp.b, lo, hi);
      v = qp.v;
      feasible = qp.feasible;
    }
    for (int i = 0; i < 2; ++i) {
      Robot& r = robots_[static_cast<std::size_t>(i)];
      r.u.v = v.segment<2>(2 * i);
      r.out.active = active;
      r.out.infeasible = !feasible;
      r.out.enforced = active ? 1 : 0;
      r.out.constraint_value = hp.a.dot(v) - hp.b;
      r.hypotheses = 0;
      r.true_constraint_value = r.c1_value = 0.0;
      r.checked = r.true_violation = r.c1_violation = r.unresolved = r.below_set = r.over_capacity = false;
      r.moments = {};
    }
  }

  /// Robot i's plant (exact ZOH integration of the true, disturbed body twist, §4.4.3) and its deadlock
  /// bookkeeping.
  void move(int i, double dist) {
    Robot& r = robots_[static_cast<std::size_t>(i)];
    r.out.v = r.model.kind == RobotModelKind::unicycle ? uni_to_body_si({r.u.v.x(), r.u.omega}, r.model.offset) : r.u.v;
    r.out.forward = r.u.v.x();
    r.out.omega = r.u.omega;
    // Deadlock (docs/simulate.md): no progress of `deadlock_progress` towards the goal for deadlock_time
    // while farther than the goal tolerance; it began when the last progress was made.
    if (r.out.goal_error < r.progress_ref - sc_.swarm.deadlock_progress || r.out.goal_error <= sc_.goal_tolerance) {
      r.progress_ref = r.out.goal_error;
      r.progress_time = t_;
    }
    r.out.stalled = sc_.controller.kind != ControllerKind::circle &&  // a moving reference: no deadlock rule
                    t_ - r.progress_time >= sc_.swarm.deadlock_time - 1e-9 * Ts_;
    Twist2 u_true = r.u;
    if (r.model.kind == RobotModelKind::unicycle) u_true.v.x() += dist;  // on the forward speed
    else u_true.v += Vec2(dist, dist);
    r.pose_at_sample = r.pose;
    r.u_held = u_true;
    r.pose = integrate_pose(r.pose, Rt_[static_cast<std::size_t>(i)].transpose(), u_true, Ts_);  // R(ψ_i): locate()'s
    locate(i);
    // The measured velocities ũ_i = u_i + w_i (draw_noise) and, for an exact prediction, their SE(2)
    // coefficients, once for all the predictions robot i takes part in.
    Twist2 u_meas = r.u;
    const Vec3& w = velocity_noise_[static_cast<std::size_t>(i)];
    u_meas.v.x() += w(0);
    u_meas.v.y() += w(1);
    u_meas.omega += w(2);
    r.u_meas = exact_prediction_ ? step_twist(u_meas, Ts_, continuous_noise_) : StepTwist{u_meas};
  }

  /// Robot i's position and R(ψ_i)ᵀ, for the neighbour search and the relative states of the next step.
  void locate(int i) {
    Robot& r = robots_[static_cast<std::size_t>(i)];
    positions_[static_cast<std::size_t>(i)] = r.pose.p;
    Rt_[static_cast<std::size_t>(i)] = r.heading_rotation(r.pose.psi).transpose();
  }

  void predict(int i) {
    Robot& r = robots_[static_cast<std::size_t>(i)];
    for (const PairView& pv : r.pairs)
      estimator(i, pv.j)->predict(r.u_meas, robots_[static_cast<std::size_t>(pv.j)].u_meas, Ts_);
  }

  /// The step to the sink: every robot (swarm_step), and for two robots the two-robot record.
  void emit(bool final) {
    if (!sink_) return;
    if (swarm_steps_) {
      for (std::size_t i = 0; i < robots_.size(); ++i) robot_steps_[i] = robots_[i].out;
      SwarmStep st;
      st.t = t_;
      st.min_distance = step_min_;
      st.closest_pair[0] = closest_[0];
      st.closest_pair[1] = closest_[1];
      st.colliding_pairs = colliding_;
      st.robots = robot_steps_;
      sink_->swarm_step(st, final);
    }
    if (n_ == 2 && robots_[0].pairs.size() == 1 && robots_[1].pairs.size() == 1)
      sink_->step(two_robot_record(final), final);
  }

  StepRecord two_robot_record(bool final) const {
    StepRecord rec;
    rec.t = t_;
    for (int i = 0; i < 2; ++i) {
      const Robot& r = robots_[static_cast<std::size_t>(i)];
      const PairView& pv = r.pairs[0];
      rec.pose[i] = r.out.pose;
      rec.rel_true[i] = pv.rel_true;
      rec.rel_hat[i] = pv.rel_hat;
      rec.pos_error[i] = pv.pos_error;
      rec.nees[i] = pv.nees;
      rec.trace_Ppp[i] = pv.trace_Ppp;
      rec.wrong_basin[i] = pv.wrong_basin;
      rec.truth_basin_weight[i] = pv.truth_basin_weight;
      if (final) continue;
      rec.v_ref[i] = r.out.v_ref;
      rec.v[i] = r.out.v;
      rec.omega[i] = r.out.omega;
      rec.u_meas[i] = r.u_meas.u;
      rec.constraint_value[i] = r.out.constraint_value;
      rec.active[i] = r.out.active;
      rec.infeasible[i] = r.out.infeasible;
      rec.hypotheses[i] = sc_.filter.family == Family::centralized ? 0 : r.hypotheses;
      rec.true_constraint_value[i] = r.true_constraint_value;
      rec.c1_value[i] = r.c1_value;
    }
    rec.distance = rec.rel_true[0].head<2>().norm();
    rec.num_ranges = robots_[0].pairs[0].num_ranges;
    for (int m = 0; m < rec.num_ranges; ++m)
      rec.ranges1[static_cast<std::size_t>(m)] = robots_[0].ranges_first[static_cast<std::size_t>(m)];
    return rec;
  }

  void finish() {
    RunSummary& s = res_.summary;
    s.steps = n_steps_;
    bool reached = true;
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      Robot& r = robots_[i];
      s.final_goal_error[i] = (controlled_point(r) - goal_at(i, n_steps_ * Ts_)).norm();
      const bool at_goal = s.final_goal_error[i] <= sc_.goal_tolerance;
      reached = reached && at_goal;
      s.robots_at_goal += at_goal ? 1 : 0;
      // Deadlocked: stalled away from the goal at the end of the run (since its last progress).
      s.deadlock_time[i] = !at_goal && r.out.stalled ? r.progress_time : -1.0;
      s.deadlocked_robots += s.deadlock_time[i] >= 0.0 ? 1 : 0;
      s.wrong_basin_steps[i] = r.wrong_basin_steps;
      s.wrong_basin_near_steps[i] = r.wrong_basin_near_steps;
      EstimationStats& es = s.estimation[i];
      es.mean = r.err.mean();
      es.rms = r.err.rms();
      es.max = r.err.max();
      es.p95 = r.errors.quantile(0.95);
      es.heading_rms = r.head.rms();
      es.nees_mean = r.nees.mean();
      if (r.near_errors.count() > 0) {
        es.near_max = r.near_errors.max();
        es.near_p95 = r.near_errors.quantile(0.95);
      }
    }
    s.reached_goal = reached;
    s.pair_min_distance.assign(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_ - 1) / 2, 0.0);
    for (int i = 0; i < n_; ++i)
      for (int k = 1; k <= row_length(i); ++k)
        s.pair_min_distance[pair_index(i, (i + k) % n_, n_)] = pair_min_[row_slot(i, k)];
    for (const char c : pair_collided_) s.collision_pairs += c;
  }

  inline static const RelState kNoEstimate = RelState::Zero();

  const Scenario& sc_;
  const ParameterSet& ps_;
  Rng rng_;
  StepSink* sink_;
  bool swarm_steps_;  ///< the sink takes swarm_step() (StepSink::wants_swarm_steps)
  int n_;
  RobotWorkers::Lease workers_;  ///< the calling thread's, kept from run to run
  double Ts_;
  int n_steps_;
  bool decentralized_, finite_range_;
  bool exact_prediction_;  ///< the estimators' prediction reads the twists' SE(2) coefficients
  bool continuous_noise_;  ///< and their continuous process noise the twists' arc moments (StepTwist::arc)
  bool begun_ = false;
  double t_ = 0.0;
  std::vector<Robot> robots_;
  std::vector<std::unique_ptr<PairEstimator>> est_;  ///< robot i's of j at i·N + j, null when out of range
  std::vector<RelState> priors_;
  std::vector<double> pair_min_;
  std::vector<double> pair_distance_;  ///< this step's centre distances, by row_slot (as pair_min_, pair_collided_)
  std::vector<char> pair_collided_;
  std::vector<RobotStep> robot_steps_;
  std::vector<Vec2> positions_;
  std::vector<Mat2> Rt_;
  std::vector<double> noise_;
  std::vector<std::size_t> noise_at_;  ///< robot i's first range noise in noise_
  std::vector<Vec2> fb_noise_;         ///< robot i's own-state feedback noise (§5.2)
  std::vector<double> offset_;         ///< robot i's point offset l (its model's), read by the others' filters
  std::vector<Vec3> velocity_noise_;   ///< w_i: vx, vy, ω
  NeighbourGrid grid_;
  double step_min_ = 0.0;
  std::array<int, 2> closest_{0, 1};
  int colliding_ = 0;
  RunResult res_;
};

}  // namespace

RunResult simulate_run(const Scenario& sc, std::uint64_t seed, StepSink* sink, int threads) {
  return SwarmRun(sc, seed, sink, threads).run();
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
      for (int i = 0; i < 2; ++i)
        (*nees_)[static_cast<std::size_t>(i)].push_back(rec.nees[static_cast<std::size_t>(i)]);
    if (next_) next_->step(rec, final);
  }
  void swarm_step(const SwarmStep& st, bool final) override {
    if (next_) next_->swarm_step(st, final);
  }
  bool wants_swarm_steps() const override { return next_ && next_->wants_swarm_steps(); }

 private:
  StepSink* next_;
  std::array<std::vector<double>, 2>* nees_;
};

/// The campaign's totals, folded one run at a time in run order (the floating-point sums then do not
/// depend on which thread finished first).
class CampaignFold {
 public:
  CampaignFold(const Scenario& sc, int runs)
      : runs_(runs), robots_(robot_count(sc)),
        with_nees_(sc.estimator.kind != EstimatorKind::offset && robot_count(sc) == 2) {
    CampaignSummary& t = out_.totals;
    t.runs = runs;
    t.robots = robots_;
    t.min_distance = std::numeric_limits<double>::infinity();
    t.min_distance_between_samples = std::numeric_limits<double>::infinity();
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
    t.min_distance_between_samples = std::min(t.min_distance_between_samples, s.min_distance_between_samples);
    t.collision_steps_between_samples += s.collision_steps_between_samples;
    for (const auto& e : s.estimation) {
      t.max_pos_error = std::max(t.max_pos_error, e.max);
      t.max_near_pos_error = std::max(t.max_near_pos_error, e.near_max);
      t.mean_p95_pos_error += e.p95 / (static_cast<double>(robots_) * runs_);
      t.mean_nees += e.nees_mean / (static_cast<double>(robots_) * runs_);
    }
    int wrong = 0;
    for (const int w : s.wrong_basin_steps) wrong += w;
    t.runs_with_wrong_basin += wrong > 0 ? 1 : 0;
    t.wrong_basin_steps += wrong;
    for (const int w : s.wrong_basin_near_steps) t.wrong_basin_near_steps += w;
    t.collision_pairs += s.collision_pairs;
    t.robots_at_goal += s.robots_at_goal;
    t.runs_with_deadlock += s.deadlocked_robots > 0 ? 1 : 0;
    t.deadlocked_robots += s.deadlocked_robots;
    t.over_capacity_steps += s.over_capacity_steps;
    t.moments_below_set_steps += s.moments_below_set_steps;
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
  int robots_;
  bool with_nees_;
  CampaignResult out_;
  RunningStats all_nees_;
  QuantileSketch median_;
};

}  // namespace

CampaignResult run_campaign(const Scenario& sc, const CampaignOptions& opt) {
  RELSAFE_DEMAND(opt.runs >= 0, "the number of runs must be >= 0");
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

CalibratedCampaign run_calibrated_campaign(const Scenario& sc, const CampaignOptions& evaluation,
                                           const std::optional<CalibrationCampaign>& calibration,
                                           const std::function<void(CampaignStage, int, int)>& progress) {
  RELSAFE_DEMAND(!calibration || calibration->seed != evaluation.seed,
                 "the calibration seed must differ from the evaluation seed");
  const auto stage = [&](CampaignOptions o, CampaignStage st) {
    if (progress) o.progress = [&progress, st](int done, int total) { progress(st, done, total); };
    return o;
  };
  CalibratedCampaign r;
  r.before = run_campaign(sc, stage(evaluation, CampaignStage::evaluation));
  if (!calibration) return r;
  r.calibrated = true;
  r.calibration = *calibration;
  CampaignOptions cal = evaluation;
  cal.runs = calibration->runs;
  cal.seed = calibration->seed;
  r.calibration_sums = run_campaign(sc, stage(cal, CampaignStage::calibration)).totals.moments;
  r.kappa = calibrated_moment_inflation(r.calibration_sums);
  Scenario calibrated = sc;
  calibrated.filter.moment_inflation = r.kappa;
  r.after = run_campaign(calibrated, stage(evaluation, CampaignStage::calibrated_evaluation));
  return r;
}

double calibrated_moment_inflation(const MomentSums& s) {
  if (s.n == 0 || !(s.A > 0.0)) return 1.0;
  const double root = (-s.B + std::sqrt(s.B * s.B + 4.0 * s.A * s.C)) / (2.0 * s.A);
  return std::max(1.0, root * root);
}

}  // namespace relsafe
