#pragma once
/// @file random.hpp
/// Seeded random numbers that give the same draws on every platform and thread count.
///
/// The generator is xoshiro256** seeded through splitmix64, with our own uniform and normal
/// transforms (the standard library's distributions are implementation-defined). A campaign derives
/// one independent stream per run from the user's seed: `run_seed(seed, k)`.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>

namespace relsafe {

/// splitmix64 step: a good 64-bit mixer, used for seeding and seed derivation.
inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Seed of run k of a campaign started with `campaign_seed`; independent of scheduling.
inline std::uint64_t run_seed(std::uint64_t campaign_seed, std::uint64_t k) {
  std::uint64_t s = campaign_seed ^ (0xD1B54A32D192ED03ULL * (k + 1));
  splitmix64(s);
  return splitmix64(s);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    std::uint64_t s = seed;
    for (auto& w : s_) w = splitmix64(s);
  }
  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform on [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  /// Standard normal by the Box–Muller transform (both values used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform01();
    while (u1 <= 0.0) u1 = uniform01();
    const double u2 = uniform01();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Scalar additive noise: none, uniform on [−half_width, half_width], or Gaussian N(0, σ²).
struct NoiseModel {
  enum class Kind { none, uniform, gaussian };
  Kind kind = Kind::none;
  double scale = 0.0;  ///< half-width (uniform) or standard deviation σ (Gaussian)

  static NoiseModel none() { return {}; }
  static NoiseModel uniform(double half_width) { return {Kind::uniform, half_width}; }
  static NoiseModel gaussian(double sigma) { return {Kind::gaussian, sigma}; }

  double sample(Rng& rng) const {
    switch (kind) {
      case Kind::uniform: return rng.uniform(-scale, scale);
      case Kind::gaussian: return scale * rng.normal();
      case Kind::none: break;
    }
    return 0.0;
  }
  /// `out.size()` draws in order: the same numbers as that many calls of sample(), with the kind
  /// dispatched once and the generator's state in a local copy, so that it stays in registers.
  void fill(Rng& rng, std::span<double> out) const {
    Rng local = rng;
    const double s = scale;  // a local copy: the stores to `out` could alias the member
    switch (kind) {
      case Kind::uniform:
        for (double& w : out) w = local.uniform(-s, s);
        break;
      case Kind::gaussian:
        for (double& w : out) w = s * local.normal();
        break;
      case Kind::none:
        for (double& w : out) w = 0.0;
        break;
    }
    rng = local;
  }
  /// Variance of one draw (uniform: w²/3).
  double variance() const {
    switch (kind) {
      case Kind::uniform: return scale * scale / 3.0;
      case Kind::gaussian: return scale * scale;
      case Kind::none: break;
    }
    return 0.0;
  }
  std::string describe() const;
};

}  // namespace relsafe
