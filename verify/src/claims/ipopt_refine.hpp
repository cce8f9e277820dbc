#pragma once
// Internal: local refinement of "maximize f(x) s.t. g(x) ≤ 0, lo ≤ x ≤ hi" with Ipopt (3.11 TNLP),
// with exact first and second derivatives supplied by the caller (dual numbers in falsifier.cpp).
#include <functional>
#include <optional>
#include <span>
#include <vector>

namespace relsafe::verify::detail {

struct SmoothProblem {
  int n = 0;  ///< variables
  int m = 0;  ///< inequality constraints g_i(x) ≤ 0
  std::vector<double> lo, hi;
  /// f(x) and g(x) (g has m entries). Each callback returns false when it cannot evaluate (Ipopt
  /// then treats the point as an evaluation error): callbacks must not throw through Ipopt.
  std::function<bool(const double* x, double& f, double* g)> values;
  /// ∇f (n entries) and the Jacobian of g (m×n, row-major).
  std::function<bool(const double* x, double* grad_f, double* jac_g)> first;
  /// Lower triangle (row-major, row ≥ col, n(n+1)/2 entries) of ∇²(−σ f + Σ λ_i g_i).
  std::function<bool(const double* x, double sigma, const double* lambda, double* hess_lower)> second;
};

/// Runs Ipopt from x0 (minimizing −f). Returns the final iterate when Ipopt reports a usable point
/// (solved, solved to acceptable level, or stopped at its iteration limit), std::nullopt otherwise.
/// Serialized internally: Ipopt's linear solver (MUMPS) is not re-entrant. `max_seconds` > 0 bounds
/// Ipopt's time (its max_cpu_time; the caller's time budget).
std::optional<std::vector<double>> refine_with_ipopt(const SmoothProblem& problem, std::span<const double> x0,
                                                     int max_iterations, double max_seconds = 0.0);

}  // namespace relsafe::verify::detail
