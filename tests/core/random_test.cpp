// random.hpp: reproducible seeded streams (splitmix64 + xoshiro256**), per-run seeds, the uniform and normal
// transforms (moments checked with CLT tolerances), and NoiseModel sampling and variances.
#include "relsafe/core/random.hpp"

#include "relsafe/core/digest.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_set>
#include <vector>

namespace {
using namespace relsafe;

constexpr int kDraws = 100000;
constexpr double kSigmas = 5.0;  // CLT tolerance: 5 standard errors

// Reference xoshiro256** (Blackman & Vigna, xoshiro256starstar.c) seeded with four splitmix64 outputs, as
// random.hpp documents, written out here so that a change of generator (which would change every seeded result)
// is caught.
struct ReferenceXoshiro {
  std::uint64_t s[4];
  explicit ReferenceXoshiro(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (auto& w : s) {
      x += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      w = z ^ (z >> 31);
    }
  }
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s[1] * 5, 7) * 9;
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
  }
};

TEST(SplitMix64, PublishedReferenceOutputsFromZero) {
  // splitmix64 (Steele, Lea & Flood; Vigna's splitmix64.c) started from state 0.
  std::uint64_t state = 0;
  EXPECT_EQ(splitmix64(state), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(splitmix64(state), 0x6E789E6AA1B965F4ULL);
  EXPECT_EQ(splitmix64(state), 0x06C45D188009454FULL);
}

TEST(Rng, IsXoshiro256StarStarSeededBySplitMix) {
  for (const std::uint64_t seed : {0ULL, 1ULL, 42ULL, 0xDEADBEEFCAFEF00DULL}) {
    Rng rng(seed);
    ReferenceXoshiro ref(seed);
    for (int i = 0; i < 1000; ++i) ASSERT_EQ(rng.next_u64(), ref.next()) << "seed " << seed << " draw " << i;
  }
}

RC_GTEST_PROP(Rng, SameSeedSameSequence, (std::uint64_t seed)) {
  Rng a(seed), b(seed);
  for (int i = 0; i < 200; ++i) {
    RC_ASSERT(a.next_u64() == b.next_u64());
    RC_ASSERT(a.uniform(-2.0, 3.0) == b.uniform(-2.0, 3.0));
    RC_ASSERT(a.normal() == b.normal());
  }
}

RC_GTEST_PROP(Rng, DifferentSeedsDiffer, (std::uint64_t seed)) {
  Rng a(seed), b(seed + 1);
  int same = 0;
  for (int i = 0; i < 16; ++i) same += a.next_u64() == b.next_u64();
  RC_ASSERT(same == 0);
}

TEST(RunSeed, DistinctForTenThousandRuns) {
  for (const std::uint64_t campaign : {0ULL, 1ULL, 12345ULL, ~0ULL}) {
    std::unordered_set<std::uint64_t> seen;
    for (std::uint64_t k = 0; k < 10000; ++k) seen.insert(run_seed(campaign, k));
    EXPECT_EQ(seen.size(), 10000u) << "campaign " << campaign;
  }
  // deterministic, and different campaigns give different runs
  EXPECT_EQ(run_seed(7, 3), run_seed(7, 3));
  EXPECT_NE(run_seed(7, 3), run_seed(8, 3));
}

TEST(Rng, Uniform01InHalfOpenUnitIntervalWithTheRightMean) {
  Rng rng(99);
  double sum = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const double u = rng.uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / kDraws, 0.5, kSigmas * std::sqrt(1.0 / 12.0 / kDraws));
}

RC_GTEST_PROP(Rng, UniformStaysInItsInterval, (std::uint64_t seed)) {
  Rng rng(seed);
  const double lo = -3.0 + 2.0 * rng.uniform01(), hi = lo + 1e-3 + 5.0 * rng.uniform01();
  for (int i = 0; i < 1000; ++i) {
    const double x = rng.uniform(lo, hi);
    RC_ASSERT(x >= lo);
    RC_ASSERT(x < hi);
  }
}

TEST(Rng, NormalHasStandardMoments) {
  Rng rng(2024);
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double x = rng.normal();
    ASSERT_TRUE(std::isfinite(x));
    s1 += x;
    s2 += x * x;
    s3 += x * x * x;
    s4 += x * x * x * x;
  }
  const double n = kDraws;
  // standard errors for N(0,1): mean 1/√n, E x² √(2/n), E x³ √(15/n), E x⁴ √(96/n)
  EXPECT_NEAR(s1 / n, 0.0, kSigmas * std::sqrt(1.0 / n));
  EXPECT_NEAR(s2 / n, 1.0, kSigmas * std::sqrt(2.0 / n));
  EXPECT_NEAR(s3 / n, 0.0, kSigmas * std::sqrt(15.0 / n));
  EXPECT_NEAR(s4 / n, 3.0, kSigmas * std::sqrt(96.0 / n));
}

TEST(Rng, ConsecutiveNormalsAreUncorrelated) {
  // Box–Muller gives two draws per pair of uniforms; they must be independent (lag-1 correlation ≈ 0 with
  // standard error 1/√n), at both offsets of the pairing.
  Rng rng(31);
  double s_even = 0, s_odd = 0, prev = rng.normal();
  for (int i = 0; i < kDraws; ++i) {
    const double x = rng.normal();
    (i % 2 == 0 ? s_even : s_odd) += prev * x;
    prev = x;
  }
  const double half = kDraws / 2.0;
  EXPECT_NEAR(s_even / half, 0.0, kSigmas / std::sqrt(half));
  EXPECT_NEAR(s_odd / half, 0.0, kSigmas / std::sqrt(half));
}

TEST(Rng, NormalTailFrequency) {
  // P(|X| > 2) = 0.0455 for N(0,1); binomial standard error √(p(1−p)/n).
  Rng rng(7);
  int tail = 0;
  for (int i = 0; i < kDraws; ++i) tail += std::abs(rng.normal()) > 2.0;
  const double p = 0.04550026389635842;
  EXPECT_NEAR(double(tail) / kDraws, p, kSigmas * std::sqrt(p * (1 - p) / kDraws));
}

TEST(NoiseModel, UniformVarianceIsHalfWidthSquaredOverThree) {
  for (const double w : {0.05, 0.5, 2.0}) {
    const NoiseModel m = NoiseModel::uniform(w);
    EXPECT_DOUBLE_EQ(m.variance(), w * w / 3.0);
    Rng rng(11);
    double s1 = 0, s2 = 0;
    for (int i = 0; i < kDraws; ++i) {
      const double x = m.sample(rng);
      ASSERT_GE(x, -w);
      ASSERT_LE(x, w);
      s1 += x;
      s2 += x * x;
    }
    // uniform on [−w, w]: Var(x) = w²/3, Var(x²) = w⁴/5 − w⁴/9 = 4w⁴/45
    EXPECT_NEAR(s1 / kDraws, 0.0, kSigmas * std::sqrt(w * w / 3.0 / kDraws)) << w;
    EXPECT_NEAR(s2 / kDraws, w * w / 3.0, kSigmas * std::sqrt(4.0 * w * w * w * w / 45.0 / kDraws)) << w;
  }
}

TEST(NoiseModel, GaussianVarianceIsSigmaSquared) {
  const NoiseModel m = NoiseModel::gaussian(0.3);
  EXPECT_DOUBLE_EQ(m.variance(), 0.09);
  Rng rng(12);
  double s2 = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double x = m.sample(rng);
    s2 += x * x;
  }
  EXPECT_NEAR(s2 / kDraws, 0.09, kSigmas * 0.09 * std::sqrt(2.0 / kDraws));
}

TEST(NoiseModel, NoneIsZero) {
  const NoiseModel m = NoiseModel::none();
  Rng rng(1);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(m.sample(rng), 0.0);
  EXPECT_EQ(m.variance(), 0.0);
  EXPECT_EQ(m.describe(), "none");
}

// fill() is sample() called out.size() times: the same bits, and the generator left where those calls
// leave it (a Gaussian's spare included: odd counts, and a draw after the fill).
RC_GTEST_PROP(NoiseModel, FillDrawsWhatSampleDraws, (std::uint64_t seed)) {
  const int kind = *rc::gen::inRange(0, 3);
  const NoiseModel m = kind == 0   ? NoiseModel::uniform(0.5)
                       : kind == 1 ? NoiseModel::gaussian(0.7)
                                   : NoiseModel::none();
  const auto first = static_cast<std::size_t>(*rc::gen::inRange(0, 8));
  const auto second = static_cast<std::size_t>(*rc::gen::inRange(0, 8));
  Rng by_fill(seed), by_sample(seed);
  std::vector<double> a(first), b(second);
  m.fill(by_fill, a);
  m.fill(by_fill, b);
  for (std::size_t i = 0; i < first; ++i) RC_ASSERT(a[i] == m.sample(by_sample));
  for (std::size_t i = 0; i < second; ++i) RC_ASSERT(b[i] == m.sample(by_sample));
  RC_ASSERT(by_fill.normal() == by_sample.normal());
  RC_ASSERT(by_fill.next_u64() == by_sample.next_u64());
}

TEST(NoiseModel, DescribeNamesKindAndScale) {
  EXPECT_NE(NoiseModel::uniform(0.5).describe().find("uniform"), std::string::npos);
  EXPECT_NE(NoiseModel::uniform(0.5).describe().find("0.5"), std::string::npos);
  EXPECT_NE(NoiseModel::gaussian(0.25).describe().find("gaussian"), std::string::npos);
  EXPECT_NE(NoiseModel::gaussian(0.25).describe().find("0.25"), std::string::npos);
}

// The file checksum (digest.hpp): the published FNV-1a 64 test vectors, and bytes above 0x7F read unsigned.
TEST(Digest, Fnv1a64MatchesTheReferenceVectors) {
  EXPECT_EQ(fnv1a64_hex(""), "cbf29ce484222325");
  EXPECT_EQ(fnv1a64_hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fnv1a64_hex("foobar"), "85944171f73967e8");
  EXPECT_EQ(fnv1a64_hex(std::string("\0\xFFx", 3)), "d6c3b01869e739c8");
}

}  // namespace
