#pragma once
/// @file checkers.hpp
/// Reusable invariant checkers for relsafe property and unit tests. Each returns a
/// `::testing::AssertionResult` (use with EXPECT_TRUE / ASSERT_TRUE, or RELSAFE_RC_CHECK in a
/// RapidCheck property) whose message says what failed and by how much.
#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

/// Inside a RapidCheck property: fails the case with the checker's message when `expr` is false.
#define RELSAFE_RC_CHECK(expr)                                    \
  do {                                                            \
    const ::testing::AssertionResult relsafe_rc_check_ = (expr);  \
    if (!relsafe_rc_check_) RC_FAIL(relsafe_rc_check_.message()); \
  } while (false)

namespace relsafe::testing {

/// π, for the tests' angles (one definition: the tests are compiled in batches).
inline constexpr double kPi = std::numbers::pi;

namespace detail {
inline std::string show_matrix(const Eigen::MatrixXd& M) {
  std::ostringstream os;
  os.precision(17);
  os << M.format(Eigen::IOFormat(Eigen::FullPrecision, 0, ", ", "; ", "", "", "[", "]"));
  return os.str();
}
}  // namespace detail

/// P is symmetric (‖P − Pᵀ‖_max ≤ tol·s) and positive semidefinite (λ_min ≥ −tol·s), s = max(1, ‖P‖_max).
template <class Derived>
::testing::AssertionResult is_symmetric_psd(const Eigen::MatrixBase<Derived>& P, double tol) {
  using Plain = typename Derived::PlainObject;  // fixed-size when P is (no allocation in long loops)
  const Plain M = P;
  if (M.rows() != M.cols()) return ::testing::AssertionFailure() << "matrix is not square";
  if (!M.allFinite())
    return ::testing::AssertionFailure() << "matrix has non-finite entries: " << detail::show_matrix(M);
  const double s = std::max(1.0, M.cwiseAbs().maxCoeff());
  const double asym = (M - M.transpose()).cwiseAbs().maxCoeff();
  if (asym > tol * s)
    return ::testing::AssertionFailure() << "asymmetry " << asym << " > " << tol * s << " in "
                                         << detail::show_matrix(M);
  const Eigen::SelfAdjointEigenSolver<Plain> es(Plain(0.5 * (M + M.transpose())), Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues().minCoeff();
  if (lmin < -tol * s)
    return ::testing::AssertionFailure() << "smallest eigenvalue " << lmin << " < " << -tol * s << " in "
                                         << detail::show_matrix(M);
  return ::testing::AssertionSuccess();
}

/// P is symmetric (as in is_symmetric_psd) and positive definite: λ_min > min_eig (default 0).
template <class Derived>
::testing::AssertionResult is_symmetric_pd(const Eigen::MatrixBase<Derived>& P, double tol, double min_eig = 0.0) {
  if (auto r = is_symmetric_psd(P, tol); !r) return r;
  using Plain = typename Derived::PlainObject;
  const Plain M = P;
  const Eigen::SelfAdjointEigenSolver<Plain> es(Plain(0.5 * (M + M.transpose())), Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues().minCoeff();
  if (!(lmin > min_eig))
    return ::testing::AssertionFailure() << "smallest eigenvalue " << lmin << " <= " << min_eig << " in "
                                         << detail::show_matrix(M);
  return ::testing::AssertionSuccess();
}

/// A ≈ B entrywise: |A − B|_max ≤ rel_tol · max(1, |B|_max) (a relative tolerance with an absolute floor).
template <class DA, class DB>
::testing::AssertionResult matrices_close(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                                          double rel_tol) {
  // For double operands the cast is a reference to A and B, and these copies are the price of one body for every
  // scalar type.
  // NOLINTNEXTLINE(performance-unnecessary-copy-initialization)
  const Eigen::MatrixXd a = A.template cast<double>(), b = B.template cast<double>();
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "shape " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x"
                                         << b.cols();
  const double scale = std::max(1.0, b.size() ? b.cwiseAbs().maxCoeff() : 0.0);
  const double err = a.size() ? (a - b).cwiseAbs().maxCoeff() : 0.0;
  if (!(err <= rel_tol * scale))
    return ::testing::AssertionFailure() << "max |A - B| = " << err << " > " << rel_tol * scale
                                         << "\nA = " << detail::show_matrix(a) << "\nB = " << detail::show_matrix(b);
  return ::testing::AssertionSuccess();
}

/// Central-difference Jacobian of f: R^n → R^m at x with step h: column j = (f(x + h e_j) − f(x − h e_j)) / 2h.
template <class F, class Vec>
Eigen::MatrixXd central_difference_jacobian(F&& f, const Vec& x, double h = 1e-6) {
  const Eigen::VectorXd x0 = x.template cast<double>();  // NOLINT(performance-unnecessary-copy-initialization)
  const Eigen::VectorXd f0 = Eigen::VectorXd(f(Vec(x0)));
  Eigen::MatrixXd J(f0.size(), x0.size());
  for (Eigen::Index j = 0; j < x0.size(); ++j) {
    Eigen::VectorXd xp = x0, xm = x0;
    xp(j) += h;
    xm(j) -= h;
    J.col(j) = (Eigen::VectorXd(f(Vec(xp))) - Eigen::VectorXd(f(Vec(xm)))) / (2.0 * h);
  }
  return J;
}

/// Smallest value of aᵀv over the box [lo, hi], by enumerating its 2^N corners (the oracle, not the formula).
template <int N>
double min_over_box_corners(const Eigen::Matrix<double, N, 1>& a, const Eigen::Matrix<double, N, 1>& lo,
                            const Eigen::Matrix<double, N, 1>& hi) {
  double best = std::numeric_limits<double>::infinity();
  for (unsigned mask = 0; mask < (1u << N); ++mask) {
    Eigen::Matrix<double, N, 1> c;
    for (int i = 0; i < N; ++i) c(i) = (mask >> i) & 1u ? hi(i) : lo(i);
    best = std::min(best, a.dot(c));
  }
  return best;
}

/// KKT conditions of min ‖v − v_ref‖² s.t. aᵀv ≤ b, lo ≤ v ≤ hi at (v, λ): λ ≥ 0, v = clip(v_ref − λa, lo, hi)
/// (stationarity with the box multipliers eliminated), v in the box, aᵀv ≤ b and λ(aᵀv − b) = 0, each to
/// tol times the instance's scale s = 1 + |b| + ‖a‖_∞ (‖v_ref‖_∞ + ‖lo‖_∞ + ‖hi‖_∞).
template <int N>
::testing::AssertionResult satisfies_kkt(const Eigen::Matrix<double, N, 1>& v_ref, const Eigen::Matrix<double, N, 1>& a,
                                         double b, const Eigen::Matrix<double, N, 1>& lo,
                                         const Eigen::Matrix<double, N, 1>& hi, const Eigen::Matrix<double, N, 1>& v,
                                         double lambda, double tol) {
  const double an = a.cwiseAbs().maxCoeff();
  const double s =
      1.0 + std::abs(b) + an * (v_ref.cwiseAbs().maxCoeff() + lo.cwiseAbs().maxCoeff() + hi.cwiseAbs().maxCoeff());
  auto fail = [&]() {
    return ::testing::AssertionFailure() << "v = " << detail::show_matrix(v.transpose()) << ", lambda = " << lambda
                                         << ": ";
  };
  if (!v.allFinite() || !std::isfinite(lambda)) return fail() << "non-finite result";
  if (lambda < -tol) return fail() << "negative multiplier";
  const Eigen::Matrix<double, N, 1> v_kkt = (v_ref - lambda * a).cwiseMax(lo).cwiseMin(hi);
  const double stat = (v - v_kkt).cwiseAbs().maxCoeff();
  if (stat > tol * (1.0 + v_ref.cwiseAbs().maxCoeff() + std::abs(lambda) * an))
    return fail() << "stationarity: |v - clip(v_ref - lambda a)| = " << stat;
  for (int i = 0; i < N; ++i)
    if (v(i) < lo(i) - tol * s || v(i) > hi(i) + tol * s) return fail() << "outside the box in coordinate " << i;
  const double g = a.dot(v) - b;
  if (g > tol * s) return fail() << "half-plane violated: a^T v - b = " << g;
  if (std::abs(lambda * g) > tol * s * (1.0 + std::abs(lambda)))
    return fail() << "complementary slackness: lambda (a^T v - b) = " << lambda * g;
  return ::testing::AssertionSuccess();
}

/// v lies in the box and minimizes aᵀv over it (compared with the 2^N corners, to tol·(1 + ‖a‖_1 ‖box‖_∞)).
template <int N>
::testing::AssertionResult minimizes_over_box(const Eigen::Matrix<double, N, 1>& a,
                                              const Eigen::Matrix<double, N, 1>& lo,
                                              const Eigen::Matrix<double, N, 1>& hi,
                                              const Eigen::Matrix<double, N, 1>& v, double tol) {
  for (int i = 0; i < N; ++i)
    if (!(v(i) >= lo(i) && v(i) <= hi(i)))
      return ::testing::AssertionFailure() << "v outside the box in coordinate " << i;
  const double best = min_over_box_corners<N>(a, lo, hi);
  const double s = 1.0 + a.cwiseAbs().sum() * std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  if (a.dot(v) > best + tol * s)
    return ::testing::AssertionFailure() << "a^T v = " << a.dot(v) << " but the best corner gives " << best;
  return ::testing::AssertionSuccess();
}

/// |x − y| ≤ rel_tol · max(1, |y|).
inline ::testing::AssertionResult near_rel(double x, double y, double rel_tol) {
  if (std::abs(x - y) <= rel_tol * std::max(1.0, std::abs(y))) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(17);
  os << x << " vs " << y << " (difference " << x - y << ", tolerance " << rel_tol * std::max(1.0, std::abs(y)) << ")";
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace relsafe::testing
