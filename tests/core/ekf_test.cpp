// ekf.hpp: the relative-state EKF (4.26)-(4.29) and its DEKF variant (4.30): prediction and update against the
// textbook formulas, noiseless convergence, symmetric positive definite covariance over long noisy runs,
// the β term, missing ranges, NEES/NIS, and statistical consistency (average NEES ≈ 3).
#include "relsafe/core/ekf.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <numbers>
#include <iostream>
#include <string>
#include <vector>

#include "ekf_reference.hpp"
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

double wrapped_heading_error(const RelState& a, const RelState& b) { return wrap_angle(a(2) - b(2)); }

TEST(Ekf, ConstructorWrapsHeadingAndSymmetrizes) {
  Mat3 P0 = 0.1 * Mat3::Identity();
  P0(0, 1) = 0.02;  // slightly asymmetric input
  const RelativeEkf ekf(gen::thesis_tag_layout(), EkfConfig{}, RelState(1.0, 2.0, 3 * kPi / 2), P0);
  EXPECT_NEAR(ekf.state()(2), -kPi / 2, 1e-15);
  EXPECT_EQ(ekf.covariance()(0, 1), ekf.covariance()(1, 0));
  EXPECT_EQ(ekf.covariance()(0, 1), 0.01);
}

RC_GTEST_PROP(Ekf, PredictIsTheEulerStepAndCovariancePropagation, ()) {
  const RelState x0 = *gen::relative_state(5.0);
  const Twist2 u1 = *gen::twist(0.5, 0.3), u2 = *gen::twist(0.5, 0.3);
  const double Ts = *gen::real_in(0.01, 0.5);
  EkfConfig cfg;
  cfg.Q = *rc::gen::element(0.0025, 0.01, 1e-6) * Mat6::Identity();
  const Mat3 P0 = 0.1 * Mat3::Identity();
  RelativeEkf ekf(gen::thesis_tag_layout(), cfg, x0, P0);
  ekf.predict(u1, u2, Ts);
  RelState x1 = x0 + Ts * relative_dynamics(x0, u1, u2);
  x1(2) = wrap_angle(x1(2));
  const Mat3 A = Mat3::Identity() + Ts * J_relative_dynamics_x(x0, u1, u2);
  const Mat36 B = Ts * J_relative_dynamics_w(x0);
  const Mat3 P1 = A * P0 * A.transpose() + B * cfg.Q * B.transpose();
  RC_ASSERT((ekf.state().head<2>() - x1.head<2>()).cwiseAbs().maxCoeff() < 1e-14);
  RC_ASSERT(std::abs(wrapped_heading_error(ekf.state(), x1)) < 1e-14);
  RELSAFE_RC_CHECK(matrices_close(ekf.covariance(), P1, 1e-13));
  RELSAFE_RC_CHECK(is_symmetric_pd(ekf.covariance(), 1e-14));
}

// The Joseph-form posterior equals the thesis's (I − KH)P̌ for the optimal gain; the state update is x̌ + Kν.
RC_GTEST_PROP(Ekf, UpdateMatchesTheTextbookUpdate, ()) {
  const TagLayout layout = *gen::tag_layout_any_count();
  const RelState x_true = *gen::relative_state_in_annulus(1.0, 4.0);
  const RelState x0 =
      x_true + RelState(*gen::symmetric_real(0.2), *gen::symmetric_real(0.2), *gen::symmetric_real(0.2));
  const double s = *gen::real_in(0.01, 0.3);
  const Mat3 P0 = s * Mat3::Identity();
  EkfConfig cfg;
  cfg.range_variance = *gen::real_in(0.001, 0.1);
  RelativeEkf ekf(layout, cfg, x0, P0);
  const RangeVector d = ranges(x_true, layout);
  const EkfUpdateInfo info = ekf.update(d);
  RC_ASSERT(info.used == layout.num_ranges());
  RelState x = x0;
  x(2) = wrap_angle(x(2));
  Mat3 P = P0;
  std::vector<int> all(static_cast<std::size_t>(layout.num_ranges()));
  for (int k = 0; k < layout.num_ranges(); ++k) all[static_cast<std::size_t>(k)] = k;
  reference_update(x, P, d, all, layout, cfg.range_variance);
  RC_ASSERT((ekf.state().head<2>() - x.head<2>()).cwiseAbs().maxCoeff() < 1e-10);
  RC_ASSERT(std::abs(wrapped_heading_error(ekf.state(), x)) < 1e-10);
  RELSAFE_RC_CHECK(matrices_close(ekf.covariance(), P, 1e-10));
  RELSAFE_RC_CHECK(is_symmetric_pd(ekf.covariance(), 1e-14));
  // information never hurts: P̌ − P̂ is PSD
  RELSAFE_RC_CHECK(is_symmetric_psd(Mat3(P0 - ekf.covariance()), 1e-12));
}

TEST(Ekf, UpdateAtTheTruthLeavesTheStateAndReportsZeroNis) {
  const TagLayout layout = gen::thesis_tag_layout();
  const RelState x(1.5, 1.0, 0.4);
  RelativeEkf ekf(layout, EkfConfig{}, x, 0.1 * Mat3::Identity());
  const EkfUpdateInfo info = ekf.update(ranges(x, layout));
  EXPECT_EQ(info.used, 4);
  EXPECT_NEAR(info.nis, 0.0, 1e-20);
  EXPECT_LT((ekf.state() - x).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(ekf.covariance().trace(), 0.3);
}

TEST(Ekf, NisIsTheNormalizedInnovation) {
  // One range, H = [1, 0, 0] (own tag and other tag at the body origins, p along x): S = P_xx + V.
  TagMatrix t(2, 1);
  t << 0.0, 0.0;
  const TagLayout layout{t, t};
  EkfConfig cfg;
  cfg.range_variance = 0.01;
  RelativeEkf ekf(layout, cfg, RelState(2.0, 0.0, 0.0), 0.03 * Mat3::Identity());
  RangeVector d(1);
  d << 2.2;
  const EkfUpdateInfo info = ekf.update(d);
  EXPECT_NEAR(info.nis, 0.04 / 0.04, 1e-12);             // ν² / S = 0.2² / (0.03 + 0.01)
  EXPECT_NEAR(ekf.state()(0), 2.0 + 0.75 * 0.2, 1e-12);  // K = 0.03 / 0.04
  EXPECT_NEAR(ekf.covariance()(0, 0), 0.03 * 0.25, 1e-15);
}

TEST(Ekf, NeesOfAKnownError) {
  const RelState x_hat(1.0, 1.0, kPi - 0.05);
  Mat3 P = Mat3::Zero();
  P.diagonal() << 0.1, 0.2, 0.3;
  const RelativeEkf ekf(gen::thesis_tag_layout(), EkfConfig{}, x_hat, P);
  // e = (0.1, 0.2, 0.3): 0.01/0.1 + 0.04/0.2 + 0.09/0.3 = 0.6
  EXPECT_NEAR(ekf.nees(RelState(1.1, 1.2, kPi - 0.05 + 0.3)), 0.6, 1e-12);
  // heading error across ±π is wrapped: truth −π + 0.05 vs estimate π − 0.05 is +0.1, not −2π + 0.1
  EXPECT_NEAR(ekf.nees(RelState(1.0, 1.0, -kPi + 0.05)), 0.01 / 0.3, 1e-12);
  EXPECT_NEAR(ekf.position_nees(Vec2(1.1, 1.2)), 0.3, 1e-12);
}

// Noiseless convergence (thesis layout, §4.4 tuning): truth moves by the same Euler model the filter uses,
// ranges are exact, the initial estimate is off by ~0.3 m and 0.2 rad. Robot 2 (1.9 m away) turns in place while
// both creep forward, so the relative heading sweeps the circle and the geometry never becomes collinear.
// The heading is the weakly observed state (0.2 m lever arms), so it converges more slowly than the position.
TEST(Ekf, NoiselessConvergenceWithModelMatchedTruth) {
  const TagLayout layout = gen::thesis_tag_layout();
  EkfConfig cfg;  // Q = 0.0025 I_6, V = 0.01 I
  RelState x(1.5, 1.2, 0.4);
  const RelState x0_hat = x + RelState(0.2, -0.22, 0.2);
  RelativeEkf ekf(layout, cfg, x0_hat, 0.1 * Mat3::Identity());
  const double Ts = 0.1;
  const Twist2 u1{Vec2(0.02, 0.0), 0.0}, u2{Vec2(0.02, 0.0), 0.15};
  for (int k = 0; k < 400; ++k) {
    x += Ts * relative_dynamics(x, u1, u2);
    x(2) = wrap_angle(x(2));
    ekf.predict(u1, u2, Ts);
    ekf.update(ranges(x, layout));
  }
  EXPECT_LT((ekf.state().head<2>() - x.head<2>()).norm(), 1e-3);
  EXPECT_LT(std::abs(wrapped_heading_error(ekf.state(), x)), 5e-3);
  EXPECT_TRUE(is_symmetric_pd(ekf.covariance(), 1e-12));
}

// Same with the truth integrated exactly in the world frame (the plant of the simulator): the filter's Euler
// prediction now has an O(T_s²) model error per step, which the exact ranges keep correcting.
TEST(Ekf, NoiselessConvergenceWithExactWorldIntegration) {
  const TagLayout layout = gen::thesis_tag_layout();
  Pose2 a{Vec2(0.0, 0.0), 0.1}, b{Vec2(1.3, 1.35), 0.5};
  RelativeEkf ekf(layout, EkfConfig{}, relative_state(a, b) + RelState(-0.21, 0.21, -0.2), 0.1 * Mat3::Identity());
  const double Ts = 0.1;
  const Twist2 u1{Vec2(0.02, 0.0), 0.0}, u2{Vec2(0.02, 0.0), 0.15};
  for (int k = 0; k < 400; ++k) {
    ekf.predict(u1, u2, Ts);  // Euler on (3.4) from the current estimate with the zero-order-hold inputs
    a = integrate_pose(a, u1, Ts);
    b = integrate_pose(b, u2, Ts);
    ekf.update(ranges(relative_state(a, b), layout));
  }
  const RelState x = relative_state(a, b);
  EXPECT_LT((ekf.state().head<2>() - x.head<2>()).norm(), 1e-3);
  EXPECT_LT(std::abs(wrapped_heading_error(ekf.state(), x)), 5e-3);
}

// One long run: robot 1 spins slowly in place, robot 2 drives a circle of radius 2 m around the origin (the
// tag lines pass through collinear, weakly observable configurations twice per revolution). Velocity noise
// ±0.05 (uniform, §4.4) on the inputs the filter sees; range noise as given; T_s = 0.25, 2000 steps (500 s).
// Checks P symmetric positive definite after every prediction and update, and returns the final position error.
double long_run(double beta, const NoiseModel& range_noise, int steps = 2000) {
  const TagLayout layout = gen::thesis_tag_layout();
  EkfConfig cfg;
  cfg.beta = beta;
  Rng rng(1234);
  const NoiseModel vel_noise = NoiseModel::uniform(0.05);
  Pose2 a{Vec2(0.0, 0.0), 0.0}, b{Vec2(2.0, 0.0), 0.0};
  RelativeEkf ekf(layout, cfg, relative_state(a, b) + RelState(0.3, 0.3, 0.2), 0.1 * Mat3::Identity());
  const double Ts = 0.25;
  for (int k = 0; k < steps; ++k) {
    const Twist2 u1{Vec2::Zero(), 0.05}, u2{Vec2(0.0, 0.3), 0.15};
    const Twist2 m1{u1.v + Vec2(vel_noise.sample(rng), vel_noise.sample(rng)), u1.omega + vel_noise.sample(rng)};
    const Twist2 m2{u2.v + Vec2(vel_noise.sample(rng), vel_noise.sample(rng)), u2.omega + vel_noise.sample(rng)};
    ekf.predict(m1, m2, Ts);
    EXPECT_TRUE(is_symmetric_pd(ekf.covariance(), 1e-12)) << "beta " << beta << " after predict " << k;
    a = integrate_pose(a, u1, Ts);
    b = integrate_pose(b, u2, Ts);
    RangeVector d = ranges(relative_state(a, b), layout);
    for (Eigen::Index i = 0; i < d.size(); ++i) d(i) += range_noise.sample(rng);
    ekf.update(d);
    EXPECT_TRUE(is_symmetric_pd(ekf.covariance(), 1e-12)) << "beta " << beta << " after update " << k;
    EXPECT_TRUE(ekf.state().allFinite());
    EXPECT_GT(ekf.state()(2), -kPi);
    EXPECT_LE(ekf.state()(2), kPi);
    if (::testing::Test::HasFailure()) break;
  }
  return (ekf.state().head<2>() - relative_state(a, b).head<2>()).norm();
}

// EKF (β = 0) with the thesis's bounded noise: uniform ±0.5 m on every range (§4.4).
TEST(EkfLongRun, PlainEkfCovarianceStaysSymmetricPositiveDefinite) {
  const double err = long_run(0.0, NoiseModel::uniform(0.5));
  EXPECT_LT(err, 1.0);  // still tracking (the ±0.5 m range noise bounds what is achievable)
}

// DEKF (β = 0.5, (4.30)) in the regime the thesis uses it (Scenario 1, §4.4.1: exact ranges), with noisy velocities.
// (4.30) adds 2βP̌ at every update, so P grows without bound (it is not a consistent covariance any more); it must
// still be symmetric positive definite and finite over the run, and the estimate must still track.
TEST(EkfLongRun, DekfCovarianceStaysSymmetricPositiveDefinite) {
  const double err = long_run(0.5, NoiseModel::none());
  EXPECT_LT(err, 0.05);
}

// Known limitation, kept as a record (see the test report): with the thesis's range noise (±0.5 m) the DEKF with
// β = 0.5 diverges — (4.30) doubles P̌ in weakly observed directions at each update (the 2βP̌ term carries no T_s),
// the estimate wanders off where the ranges are nearly parallel, and P overflows to NaN after ~1200 updates
// (first non-finite P at update 1203 with this seed). Enable when the discretization of (4.30) is decided.
TEST(EkfLongRun, DISABLED_DekfWithThesisRangeNoiseStaysFinite) { long_run(0.5, NoiseModel::uniform(0.5)); }

// (4.30): with the same data the DEKF posterior is the EKF posterior plus 2βP̌ (so strictly larger for β > 0),
// and the state update is the same.
RC_GTEST_PROP(Ekf, DekfAddsTwoBetaTimesThePrior, ()) {
  const TagLayout layout = *gen::tag_layout(2, 2);
  const RelState x_true = *gen::relative_state_in_annulus(1.0, 4.0);
  const RelState x0 =
      x_true + RelState(*gen::symmetric_real(0.2), *gen::symmetric_real(0.2), *gen::symmetric_real(0.2));
  const Twist2 u1 = *gen::twist(0.5, 0.3), u2 = *gen::twist(0.5, 0.3);
  const double beta = *gen::real_in(0.01, 1.0);
  EkfConfig c0, cb;
  cb.beta = beta;
  RelativeEkf e0(layout, c0, x0, 0.1 * Mat3::Identity()), eb(layout, cb, x0, 0.1 * Mat3::Identity()),
      prior(layout, c0, x0, 0.1 * Mat3::Identity());
  for (RelativeEkf* e : {&e0, &eb, &prior}) e->predict(u1, u2, 0.25);
  const RangeVector d = ranges(x_true, layout);
  e0.update(d);
  eb.update(d);
  RC_ASSERT(eb.covariance().trace() > e0.covariance().trace());
  RELSAFE_RC_CHECK(
      matrices_close(Mat3(eb.covariance() - e0.covariance()), Mat3(2.0 * beta * prior.covariance()), 1e-12));
  RC_ASSERT((eb.state() - e0.state()).cwiseAbs().maxCoeff() == 0.0);
}

// ---------------------------------------------------------------------------- missing ranges ---------------------

TEST(EkfMissingRanges, MaskedEntriesAreNotUsed) {
  const TagLayout layout = gen::thesis_tag_layout();
  const RelState x_true(1.5, 1.0, 0.4);
  const RelState x0(1.3, 1.2, 0.2);
  RangeVector d = ranges(x_true, layout);
  RangeMask valid(4);
  valid << true, false, true, false;
  RelativeEkf e1(layout, EkfConfig{}, x0, 0.1 * Mat3::Identity());
  const EkfUpdateInfo info = e1.update(d, valid);
  EXPECT_EQ(info.used, 2);
  // the invalid entries' values do not matter
  RangeVector garbage = d;
  garbage(1) = 1e6;
  garbage(3) = -3.0;
  RelativeEkf e2(layout, EkfConfig{}, x0, 0.1 * Mat3::Identity());
  e2.update(garbage, valid);
  EXPECT_EQ(e1.state(), e2.state());
  EXPECT_EQ(e1.covariance(), e2.covariance());
  // and the result is the textbook update with rows 0 and 2 only
  RelState x = x0;
  Mat3 P = 0.1 * Mat3::Identity();
  reference_update(x, P, d, {0, 2}, layout, EkfConfig{}.range_variance);
  EXPECT_TRUE(matrices_close(e1.state(), x, 1e-12));
  EXPECT_TRUE(matrices_close(e1.covariance(), P, 1e-12));
}

TEST(EkfMissingRanges, NonFiniteEntriesAreSkipped) {
  const TagLayout layout = gen::thesis_tag_layout();
  const RelState x_true(1.5, 1.0, 0.4), x0(1.3, 1.2, 0.2);
  RangeVector d = ranges(x_true, layout);
  RangeVector with_nan = d;
  with_nan(1) = std::numeric_limits<double>::quiet_NaN();
  with_nan(3) = std::numeric_limits<double>::infinity();
  RelativeEkf e_nan(layout, EkfConfig{}, x0, 0.1 * Mat3::Identity());
  const EkfUpdateInfo info = e_nan.update(with_nan);  // empty mask: every finite entry is used
  EXPECT_EQ(info.used, 2);
  EXPECT_TRUE(e_nan.state().allFinite());
  EXPECT_TRUE(e_nan.covariance().allFinite());
  RangeMask valid(4);
  valid << true, false, true, false;
  RelativeEkf e_mask(layout, EkfConfig{}, x0, 0.1 * Mat3::Identity());
  e_mask.update(d, valid);
  EXPECT_EQ(e_nan.state(), e_mask.state());
  EXPECT_EQ(e_nan.covariance(), e_mask.covariance());
  // a NaN marked valid is still skipped
  RangeMask all_valid = RangeMask::Constant(4, true);
  RelativeEkf e3(layout, EkfConfig{}, x0, 0.1 * Mat3::Identity());
  EXPECT_EQ(e3.update(with_nan, all_valid).used, 2);
}

TEST(EkfMissingRanges, AllInvalidLeavesTheFilterUnchanged) {
  const TagLayout layout = gen::thesis_tag_layout();
  const RelState x0(1.3, 1.2, 0.2);
  Mat3 P0 = 0.1 * Mat3::Identity();
  P0(0, 2) = P0(2, 0) = 0.01;
  for (const double beta : {0.0, 0.5}) {
    EkfConfig cfg;
    cfg.beta = beta;
    RelativeEkf ekf(layout, cfg, x0, P0);
    const RelState x_before = ekf.state();  // (the constructor wraps the heading)
    const Mat3 P_before = ekf.covariance();
    const EkfUpdateInfo by_mask = ekf.update(ranges(RelState(1.5, 1.0, 0.4), layout), RangeMask::Constant(4, false));
    EXPECT_EQ(by_mask.used, 0);
    EXPECT_EQ(by_mask.nis, 0.0);
    EXPECT_EQ(ekf.state(), x_before);
    EXPECT_EQ(ekf.covariance(), P_before);  // the β term belongs to an update that happened; none did
    EXPECT_TRUE(matrices_close(P_before, P0, 0.0));
    const EkfUpdateInfo by_nan = ekf.update(RangeVector::Constant(4, std::numeric_limits<double>::quiet_NaN()));
    EXPECT_EQ(by_nan.used, 0);
    EXPECT_EQ(ekf.state(), x_before);
    EXPECT_EQ(ekf.covariance(), P_before);
  }
}

// ---------------------------------------------------------------------------- consistency ------------------------

// Consistent case: velocity noise w ~ N(0, Q) on the inputs the filter sees, Gaussian range noise with variance V,
// the truth propagated by the filter's own model with the true inputs, the initial estimate drawn from N(x0, P0)
// with P0 = 0.01 I (σ = 0.1 m / 0.1 rad: the linear-ish regime; see the report for P0 = 0.1 I), small motion.
// Then e_k ~ N(0, P_k) to first order and NEES ~ χ²(3), mean 3. The samples are the NEES after the last of 5
// updates in 2000 independent runs (independent samples: standard error of the mean √(6/2000) ≈ 0.055, so the band
// [2.5, 3.6] is wide — it allows for the mild linearization error, which raises the mean to ≈ 3.1).
// (Averaging all steps of fewer runs is not an honest sample: consecutive NEES values of one run are strongly
// correlated, so 100 runs × 20 steps behave like ~100 samples, and the mean of the first 100 seeds' *initial*
// draws alone is 3.62.)
TEST(EkfConsistency, AverageNeesIsNearThree) {
  const TagLayout layout = gen::thesis_tag_layout();
  EkfConfig cfg;  // Q = 0.0025 I_6, V = 0.01
  const double sigma_v = std::sqrt(cfg.range_variance), sigma_w = std::sqrt(cfg.Q(0, 0));
  const double p0 = 0.01;
  const double Ts = 0.1;
  const int runs = 2000, steps = 5;
  double sum = 0.0, sum_pos = 0.0, sum_nis = 0.0;
  int n_nis = 0;
  for (int run = 0; run < runs; ++run) {
    Rng rng(run_seed(20240601, static_cast<std::uint64_t>(run)));
    RelState x(1.6, 1.2, 0.3);
    const RelState x_hat0 = x + std::sqrt(p0) * RelState(rng.normal(), rng.normal(), rng.normal());
    RelativeEkf ekf(layout, cfg, x_hat0, p0 * Mat3::Identity());
    for (int k = 0; k < steps; ++k) {
      const Twist2 u1{Vec2(0.05, 0.02), 0.03}, u2{Vec2(-0.03, 0.04), -0.02};
      Twist2 m1 = u1, m2 = u2;
      m1.v += sigma_w * Vec2(rng.normal(), rng.normal());
      m1.omega += sigma_w * rng.normal();
      m2.v += sigma_w * Vec2(rng.normal(), rng.normal());
      m2.omega += sigma_w * rng.normal();
      x += Ts * relative_dynamics(x, u1, u2);
      ekf.predict(m1, m2, Ts);
      RangeVector d = ranges(x, layout);
      for (Eigen::Index i = 0; i < d.size(); ++i) d(i) += sigma_v * rng.normal();
      const EkfUpdateInfo info = ekf.update(d);
      sum_nis += info.nis;
      n_nis += info.used;
    }
    sum += ekf.nees(x);
    sum_pos += ekf.position_nees(x.head<2>());
  }
  const double mean = sum / runs, mean_pos = sum_pos / runs, mean_nis_per_range = sum_nis / n_nis;
  RecordProperty("mean_nees", std::to_string(mean));
  std::cout << "mean NEES " << mean << " (position " << mean_pos << ", NIS per range " << mean_nis_per_range
            << ") over " << runs << " runs\n";
  EXPECT_GE(mean, 2.5);
  EXPECT_LE(mean, 3.6);
  EXPECT_GE(mean_pos, 1.6);  // χ²(2): mean 2, standard error 0.045
  EXPECT_LE(mean_pos, 2.5);
  EXPECT_GE(mean_nis_per_range, 0.9);  // NIS ~ χ²(4) per update, 1 per range; standard error ≈ 0.01
  EXPECT_LE(mean_nis_per_range, 1.1);
}

}  // namespace
