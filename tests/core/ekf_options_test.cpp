// ekf.hpp's options beyond the thesis's form: the exact prediction and the continuous process noise
// (the formulas, and the same estimate from a log at 1 Hz and at 50 Hz), per-pair and per-row range
// variances, the bias models, the common-mode error (NEES in its band where the plain model is
// over-confident), the sequential update against the joint one and the textbook update, DEKF, gating,
// the configuration of the other robot's EKF, and the constructor's checks.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "ekf_reference.hpp"
#include "relsafe/core/ekf.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/testing/checkers.hpp"
#include "relsafe/testing/generators.hpp"

namespace {
using namespace relsafe;
using relsafe::testing::is_symmetric_pd;
using relsafe::testing::is_symmetric_psd;
using relsafe::testing::matrices_close;
using relsafe::testing::reference_update;
namespace gen = relsafe::testing;
using relsafe::testing::kPi;

/// Six antennas per robot on a hexagon of radius 0.16 m (36 ranges).
TagLayout hexagon_layout() {
  const TagMatrix h = gen::regular_polygon_tags(6, 0.16);
  return TagLayout{h, h};
}

double heading_error(const RelState& a, const RelState& b) { return wrap_angle(a(2) - b(2)); }

Twist2 noisy(const Twist2& u, Rng& rng, double sigma_v, double sigma_w) {
  return {u.v + sigma_v * Vec2(rng.normal(), rng.normal()), u.omega + sigma_w * rng.normal()};
}

// ---------------------------------------------------------------------------- prediction ------------------------

RC_GTEST_PROP(EkfPredict, EveryFormIsItsFormula, ()) {
  const RelState x0 = *gen::relative_state(5.0);
  const Twist2 u1 = *gen::twist(0.5, 1.5), u2 = *gen::twist(0.5, 1.5);
  const double Ts = *gen::real_in(0.01, 1.0);
  const Mat3 P0 = 0.1 * Mat3::Identity();
  EkfConfig cfg;
  cfg.Q = 0.004 * Mat6::Identity();
  cfg.noise_density = {{{0.01, 0.02}, {0.03, 0.005}}};
  for (const EkfPrediction pred : {EkfPrediction::euler_thesis, EkfPrediction::exact_se2})
    for (const ProcessNoise noise : {ProcessNoise::per_step, ProcessNoise::continuous}) {
      cfg.prediction = pred;
      cfg.process_noise = noise;
      RelativeEkf ekf(gen::thesis_tag_layout(), cfg, x0, P0);
      ekf.predict(u1, u2, Ts);
      RelState x1;
      Mat3 Phi, Qd;
      Mat36 Ju;
      if (pred == EkfPrediction::euler_thesis) {
        x1 = x0 + Ts * relative_dynamics(x0, u1, u2);
        Phi = discrete_transition_jacobian(x0, u1, u2, Ts);
        Ju = discrete_noise_jacobian(x0, Ts);
      } else {
        x1 = propagate_relative_state(x0, u1, u2, Ts, &Phi, &Ju);
      }
      if (noise == ProcessNoise::per_step) Qd = Ju * cfg.Q * Ju.transpose();
      else if (pred == EkfPrediction::euler_thesis)
        Qd = process_noise_covariance_first_order(x0, Ts, cfg.noise_density[0], cfg.noise_density[1]);
      else Qd = process_noise_covariance(x0, u1, u2, Ts, cfg.noise_density[0], cfg.noise_density[1]);
      RC_ASSERT((ekf.state().head<2>() - x1.head<2>()).cwiseAbs().maxCoeff() < 1e-13);
      RC_ASSERT(std::abs(heading_error(ekf.state(), x1)) < 1e-13);
      RELSAFE_RC_CHECK(matrices_close(ekf.covariance(), Mat3(Phi * P0 * Phi.transpose() + Qd), 1e-13));
      RELSAFE_RC_CHECK(is_symmetric_pd(ekf.covariance(), 1e-14));
    }
}

/// A recording of two robots whose body twists are held for one second each (fast turns, up to
/// 80°/s), with the ranges of every second: the EKF predicts either once per second (a 1 Hz log) or 50
/// times with the same held twist (a 50 Hz log of the same motion), and updates at the same instants.
struct RateRun {
  RelState x;
  Mat3 P;
  double max_error = 0.0;
};

RateRun run_at_rate(const EkfConfig& cfg, int predictions_per_second, std::uint64_t seed) {
  const TagLayout layout = hexagon_layout();
  Rng rng(seed);
  Pose2 a{Vec2(0.0, 0.0), 0.0}, b{Vec2(2.5, 1.0), 2.0};
  RelativeEkf ekf(layout, cfg, relative_state(a, b) + RelState(0.1, -0.1, 0.05), 0.05 * Mat3::Identity());
  RateRun out;
  const double omega_max = 80.0 * kPi / 180.0;
  for (int k = 0; k < 60; ++k) {
    RangeVector d = ranges(relative_state(a, b), layout);
    for (Eigen::Index j = 0; j < d.size(); ++j) d(j) += 0.05 * rng.normal();
    ekf.update(d);
    out.max_error = std::max(out.max_error, (ekf.state().head<2>() - relative_state(a, b).head<2>()).norm());
    // Keep robot 2 within a few metres: it steers back towards robot 1 when it strays.
    const Vec2 to_a = a.p - b.p;
    Twist2 u1{Vec2(rng.uniform(-0.3, 0.3), rng.uniform(-0.1, 0.1)), rng.uniform(-omega_max, omega_max)};
    Twist2 u2{Vec2(rng.uniform(-0.3, 0.3), rng.uniform(-0.1, 0.1)), rng.uniform(-omega_max, omega_max)};
    if (to_a.norm() > 4.0) u2.v = 0.3 * (rotation(b.psi).transpose() * to_a).normalized();
    const Twist2 m1 = noisy(u1, rng, 0.02, 0.02), m2 = noisy(u2, rng, 0.02, 0.02);  // the logged (measured) twists
    const double dt = 1.0 / predictions_per_second;
    for (int s = 0; s < predictions_per_second; ++s) ekf.predict(m1, m2, dt);
    a = integrate_pose(a, u1, 1.0);
    b = integrate_pose(b, u2, 1.0);
  }
  out.x = ekf.state();
  out.P = ekf.covariance();
  return out;
}

// Issue: the same motion logged at 1 Hz and at 50 Hz must give the same estimate. With the exact
// prediction and the continuous noise the two runs agree to rounding (stated tolerance: 1e-9 m / rad,
// 1e-9 relative on P), whatever the turn rate; the thesis's per-step form does not, and is off by ~1 m
// at 1 Hz (one Euler step across a turn of up to 80°).
TEST(EkfRate, TheSameMotionLoggedAt1HzAnd50HzGivesTheSameEstimate) {
  EkfConfig cont = EkfConfig::continuous_time({{{4e-4, 4e-4}, {4e-4, 4e-4}}});
  cont.range_variance = 0.0025;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const RateRun slow = run_at_rate(cont, 1, seed), fast = run_at_rate(cont, 50, seed);
    EXPECT_LT((slow.x.head<2>() - fast.x.head<2>()).norm(), 1e-9) << seed;
    EXPECT_LT(std::abs(heading_error(slow.x, fast.x)), 1e-9) << seed;
    EXPECT_TRUE(matrices_close(slow.P, fast.P, 1e-9 * fast.P.cwiseAbs().maxCoeff())) << seed;
    EXPECT_LT(slow.max_error, 0.5) << seed;  // and it tracks the truth
    EkfConfig thesis;
    thesis.range_variance = 0.0025;
    const RateRun ts = run_at_rate(thesis, 1, seed), tf = run_at_rate(thesis, 50, seed);
    std::cout << "seed " << seed << ": largest position error, continuous at 1 Hz " << slow.max_error
              << " m, thesis form at 1 Hz " << ts.max_error << " m, at 50 Hz " << tf.max_error << " m\n";
    EXPECT_GT(ts.max_error, 2.0 * slow.max_error) << seed;
  }
}

// One second of prediction without updates: the noise the continuous model adds does not depend on how
// the second is split; the per-step Q adds 50 times less when the same second is cut into 50 steps.
TEST(EkfRate, ContinuousNoiseIsPerSecondPerStepNoiseIsPerCall) {
  const Twist2 u1{Vec2(0.3, 0.0), 1.2}, u2{Vec2(-0.2, 0.1), -0.7};
  const RelState x0(2.0, 1.0, 0.5);
  auto added_trace = [&](EkfConfig cfg, int steps) {
    cfg.noise_density = {{{4e-4, 4e-4}, {4e-4, 4e-4}}};
    RelativeEkf ekf(gen::thesis_tag_layout(), cfg, x0, Mat3::Zero());
    for (int k = 0; k < steps; ++k) ekf.predict(u1, u2, 1.0 / steps);
    return ekf.covariance().trace();
  };
  EkfConfig cont;
  cont.prediction = EkfPrediction::exact_se2;
  cont.process_noise = ProcessNoise::continuous;
  EXPECT_NEAR(added_trace(cont, 1) / added_trace(cont, 50), 1.0, 1e-12);
  EkfConfig per_step;  // the thesis's form: B Q Bᵀ = Ts² G Q Gᵀ per call, so about 50 times less in 50 calls
  const double ratio = added_trace(per_step, 1) / added_trace(per_step, 50);
  EXPECT_GT(ratio, 40.0);
  EXPECT_LT(ratio, 60.0);
}

// The prediction from the twists, from their step_twist and from step_twist with the arc moments (a caller
// sharing them between the robot's pairs) is the same bits, for either process-noise model.
RC_GTEST_PROP(EkfPredict, SharedStepTwistsAreTheSameBits, ()) {
  const RelState x0 = *gen::relative_state(6.0);
  const Twist2 u1 = *gen::twist(1.0, 1.0), u2 = *gen::twist(1.0, 1.0);
  const double Ts = *gen::real_in(0.01, 1.0);
  EkfConfig cfg = EkfConfig::continuous_time({{{0.01, 0.02}, {0.03, 0.005}}});
  if (*rc::gen::arbitrary<bool>()) cfg.process_noise = ProcessNoise::per_step;
  const Mat3 P0 = 0.1 * Mat3::Identity();
  RelativeEkf a(TagLayout{}, cfg, x0, P0), b = a, c = a;
  a.predict(u1, u2, Ts);
  b.predict(step_twist(u1, Ts), step_twist(u2, Ts), Ts);
  c.predict(step_twist(u1, Ts, true), step_twist(u2, Ts, true), Ts);
  RC_ASSERT(a.state() == b.state() && a.state() == c.state());
  RC_ASSERT(a.covariance() == b.covariance());
  RC_ASSERT(a.covariance() == c.covariance());
}

// ---------------------------------------------------------------------------- update forms ----------------------

// Joint and sequential updates, with per-pair or per-row variances, a common-mode error and an affine
// bias, on layouts of 1 to 8 tags per robot: both equal the textbook update with V = diag(σ_k²) + σ_c²11ᵀ,
// and report the same NIS and log det S.
RC_GTEST_PROP(EkfUpdateForms, JointAndSequentialAreTheTextbookUpdate, ()) {
  const TagLayout layout = *gen::tag_layout_any_count();
  const int nr = layout.num_ranges();
  RC_TAG(nr);
  const RelState x_true = *gen::relative_state_in_annulus(1.0, 4.0);
  const RelState x0 =
      x_true + RelState(*gen::symmetric_real(0.2), *gen::symmetric_real(0.2), *gen::symmetric_real(0.2));
  Mat3 P0 = *gen::real_in(0.01, 0.3) * Mat3::Identity();
  P0(0, 1) = P0(1, 0) = 0.3 * P0(0, 0);
  EkfConfig cfg;
  const bool per_row = *rc::gen::arbitrary<bool>();
  const double common = *rc::gen::element(0.0, 0.002, 0.05);
  cfg.common_mode_variance = common;
  cfg.pair_variance.resize(nr);
  RangeVector row(nr), offset(nr), slope(nr);
  for (int k = 0; k < nr; ++k) {
    cfg.pair_variance(k) = *gen::real_in(0.001, 0.1);
    row(k) = *gen::real_in(0.001, 0.1);
    offset(k) = *gen::symmetric_real(0.3);
    slope(k) = *gen::symmetric_real(0.05);
  }
  const int bias_kind = *rc::gen::inRange(0, 3);
  cfg.bias = bias_kind == 0   ? RangeBias::none()
             : bias_kind == 1 ? RangeBias::constant(offset)
                              : RangeBias::affine(offset, slope);
  RangeVector d = ranges(x_true, layout);
  for (int k = 0; k < nr; ++k) d(k) = offset(k) + (1.0 + slope(k)) * d(k);
  RangeMask valid = RangeMask::Constant(nr, true);
  std::vector<int> rows;
  for (int k = 0; k < nr; ++k) {
    valid(k) = nr == 1 || *rc::gen::inRange(0, 4) != 0;
    if (valid(k)) rows.push_back(k);
  }
  RC_PRE(!rows.empty());
  std::vector<double> var(static_cast<std::size_t>(nr));
  for (int k = 0; k < nr; ++k) var[static_cast<std::size_t>(k)] = per_row ? row(k) : cfg.pair_variance(k);

  RelState x = x0;
  x(2) = wrap_angle(x(2));
  Mat3 P = P0;
  reference_update(x, P, d, rows, layout, var, common, cfg.bias);
  std::array<EkfUpdateInfo, 2> info;
  std::array<RelativeEkf, 2> ekf{RelativeEkf(layout, cfg, x0, P0), RelativeEkf(layout, cfg, x0, P0)};
  for (int f = 0; f < 2; ++f) {
    EkfConfig c = cfg;
    c.update = f == 0 ? EkfUpdate::joint : EkfUpdate::sequential;
    ekf[static_cast<std::size_t>(f)] = RelativeEkf(layout, c, x0, P0);
    info[static_cast<std::size_t>(f)] = per_row ? ekf[static_cast<std::size_t>(f)].update(d, valid, row)
                                                : ekf[static_cast<std::size_t>(f)].update(d, valid);
    const RelativeEkf& e = ekf[static_cast<std::size_t>(f)];
    RC_ASSERT(info[static_cast<std::size_t>(f)].used == static_cast<int>(rows.size()));
    RC_ASSERT((e.state().head<2>() - x.head<2>()).cwiseAbs().maxCoeff() < 1e-9);
    RC_ASSERT(std::abs(heading_error(e.state(), x)) < 1e-9);
    RELSAFE_RC_CHECK(matrices_close(e.covariance(), P, 1e-9));
    RELSAFE_RC_CHECK(is_symmetric_pd(e.covariance(), 1e-14));
    RELSAFE_RC_CHECK(is_symmetric_psd(Mat3(P0 - e.covariance()), 1e-12));  // information never hurts
  }
  RC_ASSERT(std::abs(info[0].nis - info[1].nis) <= 1e-8 * std::max(1.0, info[0].nis));
  RC_ASSERT(std::abs(info[0].log_det_S - info[1].log_det_S) <= 1e-8 * std::max(1.0, std::abs(info[0].log_det_S)));
}

// The defaults keep the thesis's one V: a pair variance equal to it, a row of it, or a zero common-mode
// term change nothing (to rounding), and the sequential form is the joint form.
TEST(EkfUpdateForms, OneVarianceThreeWays) {
  const TagLayout layout = hexagon_layout();
  const RelState x_true(1.2, -0.7, 2.0), x0(1.35, -0.55, 1.8);
  const RangeVector d = ranges(x_true, layout);
  EkfConfig a;
  RelativeEkf ea(layout, a, x0, 0.1 * Mat3::Identity());
  ea.update(d);
  EkfConfig b = a;
  b.pair_variance = RangeVector::Constant(36, a.range_variance);
  RelativeEkf eb(layout, b, x0, 0.1 * Mat3::Identity());
  eb.update(d);
  RelativeEkf ec(layout, a, x0, 0.1 * Mat3::Identity());
  ec.update(d, RangeMask(), RangeVector::Constant(36, a.range_variance));
  EkfConfig s = a;
  s.update = EkfUpdate::sequential;
  RelativeEkf es(layout, s, x0, 0.1 * Mat3::Identity());
  es.update(d);
  for (const RelativeEkf* e : {&eb, &ec, &es}) {
    EXPECT_TRUE(matrices_close(e->state(), ea.state(), 1e-12));
    EXPECT_TRUE(matrices_close(e->covariance(), ea.covariance(), 1e-12));
  }
}

// A row variance is used for that update only; a large one makes the row count for little.
TEST(EkfUpdateForms, RowVarianceWeighsTheRow) {
  const TagLayout layout = gen::thesis_tag_layout();
  const RelState x_true(1.5, 1.0, 0.4), x0(1.3, 1.2, 0.2);
  RangeVector d = ranges(x_true, layout);
  d(0) += 0.5;  // an outlier on pair 0
  for (const EkfUpdate form : {EkfUpdate::joint, EkfUpdate::sequential}) {
    EkfConfig cfg;
    cfg.update = form;
    RelativeEkf plain(layout, cfg, x0, 0.1 * Mat3::Identity()), weighed(layout, cfg, x0, 0.1 * Mat3::Identity()),
        without(layout, cfg, x0, 0.1 * Mat3::Identity());
    plain.update(d);
    RangeVector row = RangeVector::Constant(4, cfg.range_variance);
    row(0) = 1e8;  // pair 0 all but ignored in this update
    weighed.update(d, RangeMask(), row);
    RangeMask valid = RangeMask::Constant(4, true);
    valid(0) = false;
    without.update(d, valid);
    EXPECT_TRUE(matrices_close(weighed.state(), without.state(), 1e-6));
    EXPECT_TRUE(matrices_close(weighed.covariance(), without.covariance(), 1e-6));
    EXPECT_GT((plain.state() - without.state()).norm(), 0.05);
    // and the next update without a row uses the configured variances again
    RelativeEkf again(layout, cfg, x0, 0.1 * Mat3::Identity());
    again.update(d);
    EXPECT_EQ(again.state(), plain.state());
  }
}

RC_GTEST_PROP(EkfUpdateForms, SequentialDekfAddsTwoBetaTimesThePrior, ()) {
  const TagLayout layout = *gen::tag_layout(*rc::gen::inRange(1, 9), *rc::gen::inRange(1, 9));
  const RelState x_true = *gen::relative_state_in_annulus(1.0, 4.0);
  const RelState x0 =
      x_true + RelState(*gen::symmetric_real(0.2), *gen::symmetric_real(0.2), *gen::symmetric_real(0.2));
  const double beta = *gen::real_in(0.01, 1.0);
  EkfConfig c0;
  c0.update = EkfUpdate::sequential;
  c0.common_mode_variance = *rc::gen::element(0.0, 0.01);
  EkfConfig cb = c0;
  cb.beta = beta;
  RelativeEkf e0(layout, c0, x0, 0.1 * Mat3::Identity()), eb(layout, cb, x0, 0.1 * Mat3::Identity());
  const RangeVector d = ranges(x_true, layout);
  e0.update(d);
  eb.update(d);
  RELSAFE_RC_CHECK(matrices_close(Mat3(eb.covariance() - e0.covariance()), Mat3(0.2 * beta * Mat3::Identity()), 1e-12));
  RC_ASSERT((eb.state() - e0.state()).cwiseAbs().maxCoeff() == 0.0);
}

// The sequential update of ekf.cpp holds a pair's two columns of G, K and U in 2-wide lanes; each lane must
// compute its column's scalar expression. The oracle: the scalar code, written out (pairs of ranges, a last
// single one, log det S in blocks of 8), from the same predicted ranges and rows; state, covariance, NIS
// and log det S must be the same bits, with and without the common-mode state, on layouts of 1 to 8 tags.
template <int N>
struct ScalarSequentialOracle {
  double P[N][N] = {};
  double delta[N] = {};
  double nis = 0.0, log_det = 0.0, det_block = 1.0;
  int in_block = 0;
  void add(const std::array<double, N>& h, double nu, double r) {
    double g[N], k[N], u[N];
    double s = r, hd = 0.0;
    for (int i = 0; i < N; ++i) {
      double gi = 0.0;
      for (int j = 0; j < N; ++j) gi += P[i][j] * h[j];
      g[i] = gi;
    }
    for (int i = 0; i < N; ++i) {
      s += h[i] * g[i];
      hd += h[i] * delta[i];
    }
    if (!(s > 0.0)) return;
    const double inv_s = 1.0 / s, e = nu - hd, half_s = 0.5 * s;
    for (int i = 0; i < N; ++i) {
      k[i] = g[i] * inv_s;
      u[i] = g[i] - half_s * k[i];
      delta[i] += k[i] * e;
    }
    for (int i = 0; i < N; ++i) {
      for (int j = i; j < N; ++j) P[i][j] -= k[i] * u[j] + u[i] * k[j];
      for (int j = 0; j < i; ++j) P[i][j] = P[j][i];
    }
    nis += e * e * inv_s;
    det_block *= s;
    if (++in_block >= 8) flush();
  }
  void add_pair(const std::array<double, N>& h0, const std::array<double, N>& h1, double nu0, double nu1, double r0,
                double r1) {
    double g0[N], g1[N];
    for (int i = 0; i < N; ++i) {
      double a = 0.0, b = 0.0;
      for (int j = 0; j < N; ++j) {
        a += P[i][j] * h0[j];
        b += P[i][j] * h1[j];
      }
      g0[i] = a;
      g1[i] = b;
    }
    double s00 = r0, s01 = 0.0, s11 = r1, hd0 = 0.0, hd1 = 0.0;
    for (int i = 0; i < N; ++i) {
      s00 += h0[i] * g0[i];
      s01 += h0[i] * g1[i];
      s11 += h1[i] * g1[i];
      hd0 += h0[i] * delta[i];
      hd1 += h1[i] * delta[i];
    }
    const double det = s00 * s11 - s01 * s01;
    if (!(det > 0.0) || !(s00 > 0.0)) {
      add(h0, nu0, r0);
      add(h1, nu1, r1);
      return;
    }
    const double inv_det = 1.0 / det;
    const double i00 = s11 * inv_det, i01 = -s01 * inv_det, i11 = s00 * inv_det;
    const double e0 = nu0 - hd0, e1 = nu1 - hd1;
    double k0[N], k1[N], u0[N], u1[N];
    for (int i = 0; i < N; ++i) {
      k0[i] = g0[i] * i00 + g1[i] * i01;
      k1[i] = g0[i] * i01 + g1[i] * i11;
      u0[i] = g0[i] - 0.5 * (k0[i] * s00 + k1[i] * s01);
      u1[i] = g1[i] - 0.5 * (k0[i] * s01 + k1[i] * s11);
      delta[i] += k0[i] * e0 + k1[i] * e1;
    }
    for (int i = 0; i < N; ++i) {
      for (int j = i; j < N; ++j) P[i][j] -= (k0[i] * u0[j] + k1[i] * u1[j]) + (u0[i] * k0[j] + u1[i] * k1[j]);
      for (int j = 0; j < i; ++j) P[i][j] = P[j][i];
    }
    nis += e0 * e0 * i00 + 2.0 * e0 * e1 * i01 + e1 * e1 * i11;
    det_block *= det;
    in_block += 2;
    if (in_block >= 8) flush();
  }
  void flush() {
    log_det += std::log(det_block);
    det_block = 1.0;
    in_block = 0;
  }
};

template <int N>
void scalar_sequential_update(const TagLayout& layout, const EkfConfig& cfg, RelState& x, Mat3& P, const RangeVector& d,
                              const std::vector<int>& rows, const std::vector<double>& var, double& nis,
                              double& log_det) {
  RangeVector d_pred;
  RangeJacobian H;
  ranges_and_jacobian(x.head<2>(), rotation(x(2)), layout, d_pred, H);
  cfg.bias.apply(d_pred, H);
  ScalarSequentialOracle<N> su;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) su.P[i][j] = P(i, j);
  if constexpr (N == 4) su.P[3][3] = cfg.common_mode_variance;
  auto row = [&](int k) {
    std::array<double, N> h{};
    for (int c = 0; c < 3; ++c) h[static_cast<std::size_t>(c)] = H(k, c);
    if constexpr (N == 4) h[3] = 1.0;
    return h;
  };
  const auto m = rows.size();
  std::size_t i = 0;
  for (; i + 1 < m; i += 2) {
    const int a = rows[i], b = rows[i + 1];
    su.add_pair(row(a), row(b), d(a) - d_pred(a), d(b) - d_pred(b), var[static_cast<std::size_t>(a)],
                var[static_cast<std::size_t>(b)]);
  }
  if (i < m) su.add(row(rows[i]), d(rows[i]) - d_pred(rows[i]), var[static_cast<std::size_t>(rows[i])]);
  su.flush();
  for (int r = 0; r < 3; ++r) {
    x(r) += su.delta[r];
    for (int c = 0; c < 3; ++c) P(r, c) = su.P[r][c];
  }
  x(2) = wrap_angle(x(2));
  nis = su.nis;
  log_det = su.log_det;
}

RC_GTEST_PROP(EkfUpdateForms, SequentialUpdateIsItsScalarFormBitForBit, ()) {
  const TagLayout layout = *gen::tag_layout_any_count();
  const int nr = layout.num_ranges();
  const RelState x_true = *gen::relative_state_in_annulus(0.5, 6.0);
  const RelState x0 =
      x_true + RelState(*gen::symmetric_real(0.5), *gen::symmetric_real(0.5), *gen::symmetric_real(0.5));
  Mat3 P0 = *gen::real_in(0.001, 1.0) * Mat3::Identity();
  P0(0, 1) = P0(1, 0) = *gen::symmetric_real(0.5) * P0(0, 0);
  P0(1, 2) = P0(2, 1) = *gen::symmetric_real(0.5) * P0(0, 0);
  EkfConfig cfg;
  cfg.update = EkfUpdate::sequential;
  cfg.common_mode_variance = *rc::gen::element(0.0, 0.003);
  const bool per_pair = *rc::gen::arbitrary<bool>();
  if (per_pair) {
    cfg.pair_variance.resize(nr);
    for (int k = 0; k < nr; ++k) cfg.pair_variance(k) = *gen::real_in(0.001, 0.2);
  } else {
    cfg.range_variance = *gen::real_in(0.001, 0.2);
  }
  RangeVector d = ranges(x_true, layout);
  RangeMask valid = RangeMask::Constant(nr, true);
  std::vector<int> rows;
  for (int k = 0; k < nr; ++k) {
    d(k) += *gen::symmetric_real(0.3);
    valid(k) = *rc::gen::inRange(0, 5) != 0;
    if (valid(k)) rows.push_back(k);
  }
  RC_TAG(rows.size() % 2);
  std::vector<double> var(static_cast<std::size_t>(nr));
  for (int k = 0; k < nr; ++k) var[static_cast<std::size_t>(k)] = per_pair ? cfg.pair_variance(k) : cfg.range_variance;

  RelativeEkf ekf(layout, cfg, x0, P0);
  RelState x = ekf.state();
  Mat3 P = ekf.covariance();
  const EkfUpdateInfo info = ekf.update(d, valid);
  RC_ASSERT(info.used == static_cast<int>(rows.size()));
  if (rows.empty()) return;
  double nis = 0.0, log_det = 0.0;
  if (cfg.common_mode_variance == 0.0) scalar_sequential_update<3>(layout, cfg, x, P, d, rows, var, nis, log_det);
  else scalar_sequential_update<4>(layout, cfg, x, P, d, rows, var, nis, log_det);
  RC_ASSERT(ekf.state() == x);
  RC_ASSERT(ekf.covariance() == P);
  RC_ASSERT(info.nis == nis);
  RC_ASSERT(info.log_det_S == log_det);
}

TEST(EkfUpdateForms, SequentialSkipsMaskedAndNonFiniteRanges) {
  const TagLayout layout = hexagon_layout();
  const RelState x_true(1.5, 1.0, 0.4), x0(1.3, 1.2, 0.2);
  EkfConfig cfg;
  cfg.update = EkfUpdate::sequential;
  cfg.common_mode_variance = 0.004;
  RangeVector d = ranges(x_true, layout);
  RangeMask valid = RangeMask::Constant(36, true);
  RangeVector garbage = d;
  for (int k = 0; k < 36; k += 3) {
    valid(k) = false;
    garbage(k) = k % 2 ? std::numeric_limits<double>::quiet_NaN() : 1e6;
  }
  RelativeEkf e1(layout, cfg, x0, 0.1 * Mat3::Identity()), e2(layout, cfg, x0, 0.1 * Mat3::Identity());
  EXPECT_EQ(e1.update(d, valid).used, 24);
  EXPECT_EQ(e2.update(garbage, valid).used, 24);
  EXPECT_EQ(e1.state(), e2.state());
  EXPECT_EQ(e1.covariance(), e2.covariance());
  RelativeEkf e3(layout, cfg, x0, 0.1 * Mat3::Identity());
  const Mat3 P_before = e3.covariance();
  EXPECT_EQ(e3.update(d, RangeMask::Constant(36, false)).used, 0);
  EXPECT_EQ(e3.covariance(), P_before);
}

// Long noisy run with 36 ranges, a common-mode term, the exact prediction and the continuous noise: P
// stays symmetric positive definite after every prediction and update (Joseph form per range).
TEST(EkfUpdateForms, SequentialCovarianceStaysSymmetricPositiveDefiniteOverALongRun) {
  const TagLayout layout = hexagon_layout();
  EkfConfig cfg = EkfConfig::continuous_time({{{1e-3, 1e-3}, {1e-3, 1e-3}}});
  cfg.range_variance = 1e-6;  // very precise ranges: the case where the plain (I − KH)P̌ loses definiteness
  cfg.common_mode_variance = 1e-6;
  Rng rng(99);
  Pose2 a{Vec2::Zero(), 0.0}, b{Vec2(2.0, 0.0), 0.0};
  RelativeEkf ekf(layout, cfg, relative_state(a, b) + RelState(0.2, 0.2, 0.1), 0.1 * Mat3::Identity());
  for (int k = 0; k < 2000; ++k) {
    const Twist2 u1{Vec2::Zero(), 0.05}, u2{Vec2(0.0, 0.3), 0.15};
    ekf.predict(noisy(u1, rng, 0.03, 0.03), noisy(u2, rng, 0.03, 0.03), 0.25);
    ASSERT_TRUE(is_symmetric_pd(ekf.covariance(), 1e-12)) << "after predict " << k;
    a = integrate_pose(a, u1, 0.25);
    b = integrate_pose(b, u2, 0.25);
    RangeVector d = ranges(relative_state(a, b), layout);
    const double c = 1e-3 * rng.normal();
    for (Eigen::Index i = 0; i < d.size(); ++i) d(i) += c + 1e-3 * rng.normal();
    ekf.update(d);
    ASSERT_TRUE(is_symmetric_pd(ekf.covariance(), 1e-12)) << "after update " << k;
  }
  EXPECT_LT((ekf.state().head<2>() - relative_state(a, b).head<2>()).norm(), 0.05);
}

// The recommended estimator (exact prediction, continuous noise, sequential update) carries R(ψ̂) from the
// prediction through the updates by angle addition instead of a new sincos, and evaluates the sequential
// Joseph form on the upper triangle: over a long run, with headings that turn through many wraps and a
// first update whose heading correction is large (|δψ| > 1/4: the library sine), it stays on the textbook
// filter (propagate_relative_state, process_noise_covariance, reference_update: every rotation from its angle).
TEST(EkfUpdateForms, CarriedRotationAndSymmetricJosephFollowTheTextbookFilterOverALongRun) {
  const TagLayout layout = gen::thesis_tag_layout();
  const EkfConfig cfg = EkfConfig::continuous_time({{{1e-3, 2e-3}, {2e-3, 1e-3}}});
  const std::vector<double> var(static_cast<std::size_t>(layout.num_ranges()), cfg.range_variance);
  std::vector<int> rows(static_cast<std::size_t>(layout.num_ranges()));
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = static_cast<int>(k);
  Rng rng(1313);
  const double Ts = 0.25;
  RelState x(2.0, 0.5, 0.3), x_ref = x + RelState(0.3, -0.2, 0.9);
  Mat3 P_ref = 0.5 * Mat3::Identity();
  RelativeEkf ekf(layout, cfg, x_ref, P_ref);
  double largest_correction = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const Twist2 u1{Vec2(0.1, 0.0), 0.4}, u2{Vec2(0.0, 0.2), -0.7};
    const Twist2 m1 = noisy(u1, rng, 0.03, 0.03), m2 = noisy(u2, rng, 0.03, 0.03);
    ekf.predict(m1, m2, Ts);
    Mat3 Phi;
    const Mat3 Qd = process_noise_covariance(x_ref, m1, m2, Ts, cfg.noise_density[0], cfg.noise_density[1]);
    x_ref = propagate_relative_state(x_ref, m1, m2, Ts, &Phi);
    P_ref = Phi * P_ref * Phi.transpose() + Qd;
    x = propagate_relative_state(x, u1, u2, Ts);
    RangeVector d = ranges(x, layout);
    for (Eigen::Index i = 0; i < d.size(); ++i) d(i) += 0.1 * rng.normal();
    const double heading_before = x_ref(2);
    ekf.update(d);
    reference_update(x_ref, P_ref, d, rows, layout, var);
    P_ref = (0.5 * (P_ref + P_ref.transpose())).eval();
    largest_correction = std::max(largest_correction, std::abs(wrap_angle(x_ref(2) - heading_before)));
    ASSERT_TRUE(matrices_close(ekf.state(), x_ref, 1e-9)) << "step " << k;
    ASSERT_TRUE(matrices_close(ekf.covariance(), P_ref, 1e-9)) << "step " << k;
    ASSERT_EQ(ekf.covariance(), ekf.covariance().transpose()) << "step " << k;  // symmetric bit for bit
  }
  EXPECT_GT(largest_correction, 0.25);  // the library-sine branch was taken
  EXPECT_LT((ekf.state().head<2>() - x.head<2>()).norm(), 0.2);
}

// ---------------------------------------------------------------------------- correlated errors -----------------

/// Mean NEES after the last of 5 updates over independent runs (as EkfConsistency.AverageNeesIsNearThree),
/// 36 ranges whose errors share a common-mode part: ε_k = c + e_k, c ~ N(0, σ_c²), e_k ~ N(0, σ²), mean
/// correlation σ_c²/(σ_c² + σ²) across pairs. The truth moves by the exact motion with the true twists;
/// the filter sees twists with errors N(0, Q) held over each step and models them as such.
double mean_nees_with_correlated_ranges(const EkfConfig& cfg, double sigma2, double sigma_c2, int runs) {
  const TagLayout layout = hexagon_layout();
  const double Ts = 0.1, p0 = 0.01;
  double sum = 0.0;
  for (int run = 0; run < runs; ++run) {
    Rng rng(run_seed(20240917, static_cast<std::uint64_t>(run)));
    RelState x(1.8, 1.1, 0.3);
    RelativeEkf ekf(layout, cfg, x + std::sqrt(p0) * RelState(rng.normal(), rng.normal(), rng.normal()),
                    p0 * Mat3::Identity());
    const double sw = std::sqrt(cfg.Q(0, 0));
    for (int k = 0; k < 5; ++k) {
      const Twist2 u1{Vec2(0.05, 0.02), 0.3}, u2{Vec2(-0.03, 0.04), -0.2};
      ekf.predict(noisy(u1, rng, sw, sw), noisy(u2, rng, sw, sw), Ts);
      x = propagate_relative_state(x, u1, u2, Ts);
      RangeVector d = ranges(x, layout);
      const double c = std::sqrt(sigma_c2) * rng.normal();
      for (Eigen::Index i = 0; i < d.size(); ++i) d(i) += c + std::sqrt(sigma2) * rng.normal();
      ekf.update(d);
    }
    sum += ekf.nees(x);
  }
  return sum / runs;
}

// Issue: with many antennas, correlated errors treated as independent make the update over-confident
// (NEES ≈ 10 with 4 antennas on the recording). Measured here with a planted mean correlation of 0.4
// over 36 pairs: the plain model — the right marginal variance σ² + σ_c², no correlation — has a NEES far
// above the χ²(3) band; the common-mode model (V = σ²I + σ_c²11ᵀ) is in it. 1000 runs: the standard
// error of a consistent mean is √(6/1000) ≈ 0.08; band [2.5, 3.6] as in the plain consistency test.
TEST(EkfCorrelatedRanges, CommonModeTermKeepsNeesInItsBandThePlainModelDoesNot) {
  const double total = 0.01, rho = 0.4;
  const double sigma_c2 = rho * total, sigma2 = total - sigma_c2;
  EkfConfig plain;
  plain.prediction = EkfPrediction::exact_se2;
  plain.update = EkfUpdate::sequential;
  plain.range_variance = total;
  EkfConfig common = plain;
  common.range_variance = sigma2;
  common.common_mode_variance = sigma_c2;
  const int runs = 1000;
  const double nees_plain = mean_nees_with_correlated_ranges(plain, sigma2, sigma_c2, runs);
  const double nees_common = mean_nees_with_correlated_ranges(common, sigma2, sigma_c2, runs);
  EkfConfig joint = common;
  joint.update = EkfUpdate::joint;
  const double nees_joint = mean_nees_with_correlated_ranges(joint, sigma2, sigma_c2, 100);
  std::cout << "mean NEES with correlated ranges (36 pairs, correlation 0.4): plain " << nees_plain << ", common-mode "
            << nees_common << "\n";
  RecordProperty("nees_plain", std::to_string(nees_plain));
  RecordProperty("nees_common_mode", std::to_string(nees_common));
  EXPECT_GT(nees_plain, 3.6 * 2);
  EXPECT_GE(nees_common, 2.5);
  EXPECT_LE(nees_common, 3.6);
  EXPECT_NEAR(nees_joint, mean_nees_with_correlated_ranges(common, sigma2, sigma_c2, 100), 1e-6);
  // Without correlation the common-mode term is not needed: the plain model is then in the band.
  EXPECT_LE(mean_nees_with_correlated_ranges(plain, total, 0.0, runs), 3.6);
}

// ---------------------------------------------------------------------------- bias --------------------------------

/// Final estimate of a static close approach (0.56 m between the robots' centres, 6 + 6 antennas) after
/// 200 updates of ranges with the planted bias b(d) = c + s d of the recording (−0.26 m at
/// 0.75 m, −0.09 m at 6 m).
RelState estimate_with_bias(const RangeBias& model, const RelState& truth, std::uint64_t seed) {
  const TagLayout layout = hexagon_layout();
  const double c = -0.284, s = 0.0324;
  EkfConfig cfg;
  cfg.update = EkfUpdate::sequential;
  cfg.range_variance = 0.05 * 0.05;
  cfg.Q = Mat6::Zero();  // the robots stand still
  cfg.bias = model;
  Rng rng(seed);
  RelativeEkf ekf(layout, cfg, truth + RelState(0.2, -0.2, 0.2), 0.1 * Mat3::Identity());
  for (int k = 0; k < 200; ++k) {
    RangeVector d = ranges(truth, layout);
    for (Eigen::Index i = 0; i < d.size(); ++i) d(i) = c + (1.0 + s) * d(i) + 0.05 * rng.normal();
    ekf.update(d);
    ekf.predict(Twist2{}, Twist2{}, 0.1);
  }
  return ekf.state();
}

TEST(EkfRangeBias, PlantedAffineBiasIsRemoved) {
  const RelState truth(0.55, 0.12, 2.0);
  const RangeVector c = RangeVector::Constant(36, -0.284), s = RangeVector::Constant(36, 0.0324);
  const RelState affine = estimate_with_bias(RangeBias::affine(c, s), truth, 7);
  const RelState none = estimate_with_bias(RangeBias::none(), truth, 7);
  const RelState constant_far = estimate_with_bias(RangeBias::constant(RangeVector::Constant(36, -0.09)), truth, 7);
  const double r = truth.head<2>().norm();
  EXPECT_LT((affine.head<2>() - truth.head<2>()).norm(), 0.01);
  EXPECT_LT(std::abs(heading_error(affine, truth)), 0.05);
  EXPECT_LT(none.head<2>().norm(), r - 0.15);         // pulled inwards at the closest approach
  EXPECT_LT(constant_far.head<2>().norm(), r - 0.1);  // a constant fitted far away does not remove it
}

TEST(EkfRangeBias, GateJudgesTheBiasCorrectedInnovation) {
  const TagLayout layout = gen::thesis_tag_layout();
  const RelState x(1.5, 1.0, 0.4);
  RangeVector d = ranges(x, layout);
  d.array() -= 0.5;  // every range 0.5 m short (5σ), as the bias says
  EkfConfig with, without;
  with.bias = RangeBias::constant(RangeVector::Constant(4, -0.5));
  const RelativeEkf e_with(layout, with, x, 1e-4 * Mat3::Identity()),
      e_without(layout, without, x, 1e-4 * Mat3::Identity());
  RangeMask v1 = RangeMask::Constant(4, true), v2 = v1;
  EXPECT_EQ(e_with.gate(d, v1, 3.0), 0);
  EXPECT_EQ(e_without.gate(d, v2, 3.0), 4);
  // a row variance large enough accepts them all
  RangeMask v3 = RangeMask::Constant(4, true);
  EXPECT_EQ(e_without.gate(d, v3, 3.0, RangeVector::Constant(4, 1.0)), 0);
}

// ---------------------------------------------------------------------------- configuration --------------------

TEST(EkfConfiguration, SwappedConfigurationIsTheOtherRobotsView) {
  TagMatrix a(2, 3), b(2, 2);
  a << 0.2, -0.1, -0.1, 0.0, 0.17, -0.17;
  b << 0.0, 0.0, 0.15, -0.15;
  const TagLayout L{a, b};
  EkfConfig cfg;
  cfg.noise_density = {{{1.0, 2.0}, {3.0, 4.0}}};
  cfg.pair_variance.resize(6);
  RangeVector off(6), slope(6);
  for (int k = 0; k < 6; ++k) {
    cfg.pair_variance(k) = 0.01 * (k + 1);
    off(k) = -0.1 * k;
    slope(k) = 0.01 * k;
  }
  cfg.bias = RangeBias::affine(off, slope);
  for (int i = 0; i < 6; ++i) cfg.Q(i, i) = i + 1.0;
  const EkfConfig sw = cfg.swapped(L);
  EXPECT_EQ(sw.noise_density[0].linear, 3.0);
  EXPECT_EQ(sw.noise_density[1].angular, 2.0);
  EXPECT_EQ(sw.Q(0, 0), 4.0);
  EXPECT_EQ(sw.Q(5, 5), 3.0);
  const TagLayout Ls = L.swapped();
  for (int n = 0; n < 3; ++n)
    for (int m = 0; m < 2; ++m) {
      EXPECT_EQ(sw.pair_variance(Ls.range_index(m, n)), cfg.pair_variance(L.range_index(n, m)));
      EXPECT_EQ(sw.bias.offset(Ls.range_index(m, n)), cfg.bias.offset(L.range_index(n, m)));
      EXPECT_EQ(sw.bias.slope(Ls.range_index(m, n)), cfg.bias.slope(L.range_index(n, m)));
    }
  // the same pair seen from both robots has the same range: the swapped order follows it
  const Pose2 p1{Vec2(0.0, 0.0), 0.3}, p2{Vec2(1.5, -0.4), 2.0};
  const RangeVector d1 = ranges(relative_state(p1, p2), L), d2 = ranges(relative_state(p2, p1), Ls);
  EXPECT_TRUE(matrices_close(swap_pair_order(d1, L), d2, 1e-14));
  const EkfConfig back = sw.swapped(Ls);
  EXPECT_EQ(back.pair_variance, cfg.pair_variance);
  EXPECT_EQ(back.bias.slope, cfg.bias.slope);
}

TEST(EkfConfiguration, ConstructorRejectsInconsistentConfigurations) {
  const TagLayout L = gen::thesis_tag_layout();
  auto message = [&](const EkfConfig& c) -> std::string {
    try {
      RelativeEkf e(L, c, RelState(1.0, 0.0, 0.0), 0.1 * Mat3::Identity());
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EkfConfig c;
  c.pair_variance = RangeVector::Constant(3, 0.01);
  EXPECT_NE(message(c).find("one variance per range pair"), std::string::npos);
  c.pair_variance = RangeVector::Constant(4, 0.0);
  EXPECT_NE(message(c).find("pair variances must be > 0"), std::string::npos);
  c = EkfConfig{};
  c.bias = RangeBias::affine(RangeVector::Constant(4, 0.0), RangeVector::Constant(4, -1.0));
  EXPECT_NE(message(c).find("slopes must be > -1"), std::string::npos);
  c.bias = RangeBias::constant(RangeVector::Constant(5, 0.0));
  EXPECT_NE(message(c).find("one offset per range pair"), std::string::npos);
  c = EkfConfig{};
  c.common_mode_variance = -1.0;
  EXPECT_NE(message(c).find("common_mode_variance"), std::string::npos);
  c = EkfConfig{};
  c.noise_density[1].angular = -1.0;
  EXPECT_NE(message(c).find("noise densities"), std::string::npos);
  EXPECT_EQ(message(EkfConfig{}), "");
  RelativeEkf ok(L, EkfConfig{}, RelState(1.0, 0.0, 0.0), 0.1 * Mat3::Identity());
  EXPECT_THROW(ok.update(ranges(RelState(1.0, 0.0, 0.0), L), RangeMask(), RangeVector::Constant(3, 0.01)),
               std::invalid_argument);
}

}  // namespace
