// The twin-aware estimator (core/twin_ekf.hpp): reduces to the EKF without a twin, keeps the two
// hypotheses undecided when nothing tells them apart, separates them when the motion does, and
// recovers from a start in the wrong basin.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "relsafe/core/random.hpp"
#include "relsafe/core/twin_ekf.hpp"

namespace relsafe {
namespace {

TagLayout thesis_tag_layout() {
  TagLayout l;
  l.self.resize(2, 2);
  l.other.resize(2, 2);
  l.self << 0.2, -0.2, 0.0, 0.0;
  l.other << 0.2, -0.2, 0.0, 0.0;
  return l;
}

/// Truth propagated exactly with the same Euler step the EKF uses, so that with zero process noise
/// the only difference between the hypotheses is the one the motion makes.
RelState step(const RelState& x, const Twist2& u1, const Twist2& u2, double Ts) {
  RelState y = x + Ts * relative_dynamics(x, u1, u2);
  y(2) = wrap_angle(y(2));
  return y;
}

/// Without a twin the bank is the plain EKF bit for bit: `steps` updates with the ranges of `truth` plus
/// `noise` σ, each followed by a prediction over Ts with the twists held (truth moved by `move`).
template <class Move>
void expect_bank_is_the_plain_ekf(const TagLayout& l, const EkfConfig& cfg, const RelState& x0, RelState truth,
                                  const Twist2& u1, const Twist2& u2, double Ts, double noise, int steps, Move move) {
  const Mat3 P0 = 0.1 * Mat3::Identity();
  TwinEkf bank(l, cfg, TwinEkfConfig{}, x0, P0);
  RelativeEkf ekf(l, cfg, x0, P0);
  ASSERT_EQ(bank.hypothesis_count(), 1);
  Rng rng(4);
  for (int k = 0; k < steps; ++k) {
    RangeVector d = ranges(truth, l);
    for (Eigen::Index j = 0; j < d.size(); ++j) d(j) += noise * rng.normal();
    bank.update(d);
    ekf.update(d);
    ASSERT_EQ(bank.state(), ekf.state());
    ASSERT_EQ(bank.covariance(), ekf.covariance());
    bank.predict(u1, u2, Ts);
    ekf.predict(u1, u2, Ts);
    truth = move(truth, u1, u2, Ts);
  }
}

TEST(TwinEkf, WithoutATwinItIsThePlainEkfBitForBit) {
  TagLayout l = thesis_tag_layout();
  l.self.conservativeResize(2, 3);
  l.self.col(2) = Vec2(0.0, 0.2);  // three non-collinear own tags: no twin
  expect_bank_is_the_plain_ekf(l, EkfConfig{}, RelState(0.3, -4.0, 3.0), RelState(0.0, -4.2, std::numbers::pi),
                               {Vec2(0.0, -0.2), 0.05}, {Vec2(0.0, -0.2), 0.0}, 0.25, 0.1, 100, step);
}

TEST(TwinEkf, StartsWithThePriorAndItsMirror) {
  const TagLayout l = thesis_tag_layout();
  const RelState x0(0.5, -3.0, 2.5);
  TwinEkfConfig tc;
  tc.prior_twin_weight = 0.2;
  const TwinEkf bank(l, EkfConfig{}, tc, x0, 0.1 * Mat3::Identity());
  ASSERT_EQ(bank.hypothesis_count(), 2);
  EXPECT_EQ(bank.hypothesis(0).state(), x0);
  EXPECT_NEAR((bank.hypothesis(1).state() - RelState(0.5, 3.0, -2.5)).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(bank.weight(1), 0.2);
  EXPECT_FALSE(bank.resolved());
  EXPECT_EQ(bank.hypotheses_above(tc.constraint_weight), 2);
}

// No motion, no noise: the ranges of a pose and its twin are identical, so nothing may move the weights.
TEST(TwinEkf, NothingSeparatesTheHypothesesWithoutMotion) {
  const TagLayout l = thesis_tag_layout();
  const RelState truth(0.4, -3.0, 2.8);
  EkfConfig cfg;
  cfg.Q.setZero();
  TwinEkf bank(l, cfg, TwinEkfConfig{}, truth, 0.01 * Mat3::Identity());
  for (int k = 0; k < 200; ++k) {
    bank.update(ranges(truth, l));
    bank.predict(Twist2{}, Twist2{}, 0.25);
  }
  EXPECT_NEAR(bank.weight(0), 0.5, 1e-9);
  EXPECT_NEAR(bank.weight(1), 0.5, 1e-9);
  EXPECT_FALSE(bank.resolved());
}

// Motion along the own tag line with no rotation is mirror-symmetric: it cannot separate the twins either.
TEST(TwinEkf, MotionAlongTheTagLineDoesNotSeparate) {
  const TagLayout l = thesis_tag_layout();
  RelState truth(0.4, -3.0, 2.8);
  EkfConfig cfg;
  cfg.Q = 1e-6 * Mat6::Identity();
  TwinEkf bank(l, cfg, TwinEkfConfig{}, truth, 0.01 * Mat3::Identity());
  const Twist2 u1{Vec2(0.3, 0.0), 0.0}, u2{};
  for (int k = 0; k < 200; ++k) {
    bank.update(ranges(truth, l));
    bank.predict(u1, u2, 0.25);
    truth = step(truth, u1, u2, 0.25);
  }
  EXPECT_NEAR(bank.weight(0), 0.5, 1e-6);
}

// A planted wrong-basin start — the prior is the mirror twin of the truth and trusted (weight 0.99) —
// is overturned by motion across the tag line: the bank switches and its output ends at the truth.
TEST(TwinEkf, RecoversFromAWrongBasinStartWhenTheMotionSeparates) {
  const TagLayout l = thesis_tag_layout();
  const TwinStructure ts = twin_structure(l);
  RelState truth(0.1, -5.0, std::numbers::pi);
  TwinEkfConfig tc;
  tc.prior_twin_weight = 0.01;  // trust the (wrong) prior
  EkfConfig cfg;
  cfg.range_variance = 0.01;
  TwinEkf bank(l, cfg, tc, mirror_twin(truth, ts), 0.05 * Mat3::Identity());
  RelativeEkf plain(l, cfg, mirror_twin(truth, ts), 0.05 * Mat3::Identity());
  ASSERT_TRUE(in_wrong_basin(bank.state().head<2>(), truth, ts));
  Rng rng(8);
  const Twist2 u1{Vec2(0.0, -0.2), 0.0}, u2{Vec2(0.0, -0.2), 0.0};  // approaching head-on (ψ = π)
  int first_right = -1, plain_wrong = 0;
  for (int k = 0; k < 60; ++k) {
    RangeVector d = ranges(truth, l);
    for (Eigen::Index j = 0; j < d.size(); ++j) d(j) += 0.1 * rng.normal();
    bank.update(d);
    plain.update(d);
    if (first_right < 0 && !in_wrong_basin(bank.state().head<2>(), truth, ts)) first_right = k;
    plain_wrong += in_wrong_basin(plain.state().head<2>(), truth, ts) ? 1 : 0;
    bank.predict(u1, u2, 0.25);
    plain.predict(u1, u2, 0.25);
    truth = step(truth, u1, u2, 0.25);
  }
  EXPECT_GE(first_right, 1) << "the first update cannot tell (identical ranges)";
  EXPECT_LE(first_right, 40) << "the wrong start must be detected within 10 s of motion";
  EXPECT_GE(bank.switches(), 1);
  EXPECT_TRUE(bank.resolved());
  EXPECT_FALSE(in_wrong_basin(bank.state().head<2>(), truth, ts));
  EXPECT_LT((bank.state().head<2>() - truth.head<2>()).norm(), 0.5);
  EXPECT_GE(plain_wrong, 50) << "the plain EKF started there stays in the wrong basin";
}

// Release (TwinEkfConfig::release_updates): however confident the weights, the minority stays
// constrained until enough counted updates have passed since the last switch; until then the two EKFs
// run independently, so hypothesis 0 is the plain EKF bit for bit. With release_updates 0 the filter
// sees the bare weights (the behaviour that let §5.2 drop the twin's constraint after a few updates).
TEST(TwinEkf, KeepsTheTwinConstrainedUntilReleased) {
  const TagLayout l = thesis_tag_layout();
  RelState truth(0.1, -5.0, std::numbers::pi);
  TwinEkfConfig tc;
  tc.release_updates = 30;
  EkfConfig cfg;
  cfg.range_variance = 0.01;
  TwinEkf bank(l, cfg, tc, truth, 0.05 * Mat3::Identity());
  TwinEkfConfig bare = tc;
  bare.release_updates = 0;
  TwinEkf old(l, cfg, bare, truth, 0.05 * Mat3::Identity());
  RelativeEkf plain(l, cfg, truth, 0.05 * Mat3::Identity());
  Rng rng(8);
  const Twist2 u1{Vec2(0.0, -0.2), 0.0}, u2{Vec2(0.0, -0.2), 0.0};
  int confident_early = 0, released_at = -1;
  for (int k = 0; k < 80; ++k) {
    RangeVector d = ranges(truth, l);
    for (Eigen::Index j = 0; j < d.size(); ++j) d(j) += 0.1 * rng.normal();
    bank.update(d);
    old.update(d);
    plain.update(d);
    const int m = 1 - bank.dominant();
    if (!bank.released()) {
      EXPECT_LT(bank.counted_since_switch(), 30);
      EXPECT_GE(bank.constraint_weight(m), tc.constraint_weight) << "step " << k;
      EXPECT_EQ(bank.constraint_weight(bank.dominant()), bank.weight(bank.dominant()));
      ASSERT_EQ(bank.hypothesis(0).state(), plain.state()) << "unreleased: independent members, step " << k;
      confident_early += bank.weight(m) < tc.constraint_weight ? 1 : 0;
    } else if (released_at < 0) {
      released_at = k;
    }
    EXPECT_EQ(old.constraint_weight(1 - old.dominant()), old.weight(1 - old.dominant()));
    bank.predict(u1, u2, 0.25);
    old.predict(u1, u2, 0.25);
    plain.predict(u1, u2, 0.25);
    truth = step(truth, u1, u2, 0.25);
  }
  EXPECT_GT(confident_early, 0) << "the weights alone would have dropped the twin's constraint early";
  EXPECT_GE(released_at, 30);
  EXPECT_TRUE(bank.released());
  EXPECT_EQ(bank.constraint_weight(1 - bank.dominant()), bank.weight(1 - bank.dominant()));
}

TEST(TwinEkf, MixtureWhileUnresolvedCoversBothHypotheses) {
  const TagLayout l = thesis_tag_layout();
  const RelState x0(0.0, -3.0, std::numbers::pi);
  const TwinEkf bank(l, EkfConfig{}, TwinEkfConfig{}, x0, 0.01 * Mat3::Identity());
  // Equal weights: the mean is on the mirror line and the covariance spans ±3 m in y.
  EXPECT_NEAR(bank.state()(1), 0.0, 1e-12);
  EXPECT_NEAR(bank.covariance()(1, 1), 9.0 + 0.01, 1e-9);
  EXPECT_LT(bank.nees(x0), 3.0) << "the mixture is honest about the ambiguity";
}

// Every EkfConfig option runs in the bank: without a twin (six antennas on a hexagon) it is the plain EKF
// bit for bit with the continuous-time model, a common-mode term and an affine bias.
TEST(TwinEkf, WithoutATwinItIsThePlainEkfForEveryOption) {
  TagMatrix hex(2, 6);
  for (int i = 0; i < 6; ++i)
    hex.col(i) = 0.16 * Vec2(std::cos(i * std::numbers::pi / 3), std::sin(i * std::numbers::pi / 3));
  EkfConfig cfg = EkfConfig::continuous_time({{{1e-3, 1e-3}, {1e-3, 1e-3}}});
  cfg.common_mode_variance = 0.004;
  cfg.bias = RangeBias::affine(RangeVector::Constant(36, -0.2), RangeVector::Constant(36, 0.03));
  const auto exact = [](const RelState& x, const Twist2& a, const Twist2& b, double Ts) {
    return propagate_relative_state(x, a, b, Ts);
  };
  expect_bank_is_the_plain_ekf(TagLayout{hex, hex}, cfg, RelState(0.3, -2.0, 3.0),
                               RelState(0.0, -2.2, std::numbers::pi), {Vec2(0.0, -0.2), 0.5}, {Vec2(0.1, -0.2), -0.3},
                               1.0, 0.05, 50, exact);
}

// The wrong-basin recovery with four collinear antennas per robot (a twin exists for any number of
// collinear tags), the exact prediction, the continuous noise and the sequential update.
TEST(TwinEkf, RecoversFromAWrongBasinStartWithFourCollinearTagsAndTheContinuousModel) {
  TagMatrix line(2, 4);
  line << 0.3, 0.1, -0.1, -0.3, 0.0, 0.0, 0.0, 0.0;
  const TagLayout l{line, line};
  const TwinStructure ts = twin_structure(l);
  ASSERT_TRUE(ts.exists());
  RelState truth(0.1, -5.0, std::numbers::pi);
  TwinEkfConfig tc;
  tc.prior_twin_weight = 0.01;
  EkfConfig cfg = EkfConfig::continuous_time({{{1e-4, 1e-4}, {1e-4, 1e-4}}});
  cfg.range_variance = 0.01;
  TwinEkf bank(l, cfg, tc, mirror_twin(truth, ts), 0.05 * Mat3::Identity());
  ASSERT_EQ(bank.hypothesis_count(), 2);
  Rng rng(8);
  const Twist2 u1{Vec2(0.0, -0.2), 0.0}, u2{Vec2(0.0, -0.2), 0.0};
  for (int k = 0; k < 60; ++k) {
    RangeVector d = ranges(truth, l);
    for (Eigen::Index j = 0; j < d.size(); ++j) d(j) += 0.1 * rng.normal();
    bank.update(d);
    bank.predict(u1, u2, 0.25);
    truth = propagate_relative_state(truth, u1, u2, 0.25);
  }
  EXPECT_GE(bank.switches(), 1);
  EXPECT_TRUE(bank.resolved());
  EXPECT_FALSE(in_wrong_basin(bank.state().head<2>(), truth, ts));
}

// The motion evidence compares the motion with the velocity noise of the step: independent of Ts for the
// per-step Q, proportional to Ts for white noise (Q_step = Q_c / Ts: a longer step averages more noise away).
TEST(TwinEkf, MotionEvidenceFollowsTheNoiseModel) {
  const TagLayout l = thesis_tag_layout();
  const RelState x(0.4, -2.0, 2.5);
  const Twist2 u1{Vec2(0.1, -0.2), 0.1}, u2{Vec2(0.0, -0.2), -0.05};
  const TwinEkf per_step(l, EkfConfig{}, TwinEkfConfig{}, x, 0.1 * Mat3::Identity());
  EXPECT_NEAR(per_step.motion_evidence(x, u1, u2, 0.02), per_step.motion_evidence(x, u1, u2, 1.0),
              1e-9 * per_step.motion_evidence(x, u1, u2, 1.0));
  EkfConfig c;
  c.process_noise = ProcessNoise::continuous;
  const TwinEkf cont(l, c, TwinEkfConfig{}, x, 0.1 * Mat3::Identity());
  EXPECT_GT(cont.motion_evidence(x, u1, u2, 1.0), 0.0);
  EXPECT_NEAR(cont.motion_evidence(x, u1, u2, 1.0), 50.0 * cont.motion_evidence(x, u1, u2, 0.02),
              1e-9 * cont.motion_evidence(x, u1, u2, 1.0));
  // the default densities are the thesis's Q at its T_s = 0.25 s: the same evidence there
  EXPECT_NEAR(cont.motion_evidence(x, u1, u2, 0.25), per_step.motion_evidence(x, u1, u2, 0.25),
              1e-9 * per_step.motion_evidence(x, u1, u2, 0.25));
}

}  // namespace
}  // namespace relsafe
