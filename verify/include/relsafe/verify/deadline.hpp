#pragma once
/// @file deadline.hpp
/// A wall-clock safety net for the searches (falsifier, counterexample builder, witness search of a
/// certificate, sensor-geometry search). Verdicts are decided by the count budgets (evaluations,
/// starts, boxes), so they do not depend on timing; a deadline only stops a search that would run far
/// longer than asked, and the search then says so (stopped by the "time budget"). A search stopped by
/// it never turns that into a verdict: falsified still needs an exactly re-checked witness, otherwise
/// the claim stays unknown (docs/claims.md, "Time budget").
#include <chrono>
#include <optional>

namespace relsafe::verify {

class Deadline {
 public:
  using Clock = std::chrono::steady_clock;
  /// No deadline.
  Deadline() = default;
  /// `seconds` from now; none when seconds is not finite and positive.
  static Deadline after(double seconds);
  bool set() const { return at_.has_value(); }
  /// Reads the clock: true once the deadline is past.
  bool passed() const { return at_ && Clock::now() >= *at_; }
  /// Seconds left (≥ 0), or +∞ without a deadline.
  double remaining() const;

 private:
  std::optional<Clock::time_point> at_;
};

/// The stopping reasons reported by the searches.
inline constexpr const char* kStoppedByEvaluations = "evaluation budget";
inline constexpr const char* kStoppedByTime = "time budget";

}  // namespace relsafe::verify
