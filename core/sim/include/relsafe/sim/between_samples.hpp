#pragma once
/// @file between_samples.hpp
/// The distance between two robots between samples, while both hold their inputs (docs/simulate.md,
/// "Between samples"): exact when neither turns, a certified lower bound under constant twists.
#include <algorithm>
#include <cmath>

#include "relsafe/core/se2.hpp"

namespace relsafe {

/// Smallest ‖d0 + s(d1 − d0)‖ over s ∈ [0, 1], in closed form: the segment's point nearest the origin,
/// s* = clamp(−d0ᵀΔ/‖Δ‖², 0, 1) with Δ = d1 − d0. When both robots translate with constant world
/// velocities over a step (held inputs, no rotation), their relative position moves on this segment and
/// this is the exact minimum distance between the two samples.
inline double segment_min_norm(const Vec2& d0, const Vec2& d1) {
  const Vec2 delta = d1 - d0;
  const double dd = delta.squaredNorm();
  const double ends = std::min(d0.norm(), d1.norm());
  if (!(dd > 0.0)) return ends;
  const double s = std::clamp(-d0.dot(delta) / dd, 0.0, 1.0);
  return std::min(ends, (d0 + s * delta).norm());
}

/// A rigid body under a constant body twist (v, ω) for dt (integrate_pose) moves on a circle at the
/// constant speed ‖v‖, so its acceleration has norm ‖v‖|ω|; the distance between its position at time τ
/// and the chord point at the same τ (linear interpolation of the two samples) is at most
/// ‖v‖|ω|τ(dt − τ)/2 ≤ ‖v‖|ω|dt²/8 (interpolation error of a curve with ‖c''‖ ≤ A). 0 when ω = 0.
inline double arc_chord_deviation_bound(const Twist2& u, double dt) {
  return u.v.norm() * std::abs(u.omega) * dt * dt / 8.0;
}

/// The minimum distance of two robots over a held step [0, dt] from their poses at its two ends and
/// their twists: the chord's minimum less both deviation bounds (exact when both ω are 0).
inline double held_step_min_distance(const Vec2& p_i0, const Vec2& p_j0, const Vec2& p_i1, const Vec2& p_j1,
                                     const Twist2& u_i, const Twist2& u_j, double dt) {
  return segment_min_norm(p_j0 - p_i0, p_j1 - p_i1) - arc_chord_deviation_bound(u_i, dt) -
         arc_chord_deviation_bound(u_j, dt);
}

}  // namespace relsafe
