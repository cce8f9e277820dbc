// observability.hpp, degeneracy.hpp, observability_gramian.hpp: the information matrix from core's
// Jacobian (4.28), its closed-form spectrum, the exact degeneracy flags, maps and the Gramian.
#include "relsafe/verify/observability.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "observability_kernel.hpp"  // internal (verify/src): cos_acos_third
#include "relsafe/sim/input_error.hpp"
#include "relsafe/testing/checkers.hpp"
#include "relsafe/testing/generators.hpp"
#include "relsafe/verify/degeneracy.hpp"
#include "relsafe/verify/observability_gramian.hpp"

namespace {
using namespace relsafe;
using namespace relsafe::verify;
using relsafe::testing::central_difference_jacobian;
using relsafe::testing::matrices_close;
using relsafe::testing::near_rel;
namespace gen = relsafe::testing;
using relsafe::testing::kPi;
constexpr double kVar = 0.25 * 0.25;  // a range variance for the tests

/// The information at (p, ψ in degrees) as the map computes it: core's Jacobian on the rotated layout.
InformationSpectrum spectrum_deg(const TagLayout& L, double x, double y, double psi_deg) {
  const TagLayout R = rotate_other_tags(L, rotation_degrees(psi_deg));
  return information_spectrum_at(RelState(x, y, 0.0), R, kVar);
}

// ---- spectrum ---------------------------------------------------------------------------------

TEST(InformationSpectrum, ThesisLayoutCollinearIsRankOneWithExactEigenvalues) {
  // Robot 2 two metres ahead on robot 1's x axis, same heading: all four tags on the x axis.
  // Every lever arm is ±x, so H = [±1, 0, 0] row-wise and I = diag(4/σ², 0, 0).
  const TagLayout L = gen::thesis_tag_layout();
  const InformationSpectrum s = information_spectrum_at(RelState(2.0, 0.0, 0.0), L, kVar);
  EXPECT_EQ(s.eig[0], 0.0);
  EXPECT_EQ(s.eig[1], 0.0);
  EXPECT_NEAR(s.eig[2], 4.0 / kVar, 1e-12);
  EXPECT_EQ(s.rank(), 1);
  EXPECT_TRUE(std::isinf(s.condition()));
  EXPECT_TRUE(std::isinf(s.crlb_position));
}

TEST(InformationSpectrum, ZeroJacobianHasRankZero) {
  RangeJacobian H = RangeJacobian::Zero(4, 3);
  const InformationSpectrum s = information_spectrum(H, kVar);
  EXPECT_EQ(s.rank(), 0);
  EXPECT_EQ(s.eig[2], 0.0);
}

RC_GTEST_PROP(InformationSpectrum, MatchesIterativeSolverAndSvd, ()) {
  const TagLayout L = *gen::tag_layout_any_count();
  const RelState x = *gen::relative_state_in_annulus(0.5, 8.0);
  const RangeJacobian H = relative_range_jacobian(x, L);
  const InformationSpectrum fast = information_spectrum(H, kVar);
  const Mat3 I = information_matrix(x, L, kVar);
  const InformationSpectrum ref = symmetric_spectrum(I);
  const double scale = std::max(ref.eig[2], 1e-300);
  for (int i = 0; i < 3; ++i) RC_ASSERT(std::abs(fast.eig[i] - ref.eig[i]) <= 1e-12 * scale);
  // λ_min against the smallest singular value of V^{-1/2} H (accurate near rank loss).
  const Eigen::MatrixXd J = Eigen::MatrixXd(H) / std::sqrt(kVar);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  const double s_min = J.rows() >= 3 ? svd.singularValues()(2) : 0.0;  // fewer than 3 ranges: rank < 3
  RC_ASSERT(std::abs(fast.eig[0] - s_min * s_min) <= 1e-9 * s_min * s_min + 1e-14 * scale);
  RC_ASSERT(fast.eig[0] <= fast.eig[1]);
  RC_ASSERT(fast.eig[1] <= fast.eig[2]);
}

TEST(InformationSpectrum, SmallEigenvalueAccurateNearRankLoss) {
  // Robot 2 offset by δ from the collinear line: λ_min ∝ δ² far below eps·λ_max for small δ. The
  // closed form must follow the SVD, not round to ±√eps·λ_max.
  const TagLayout L = gen::thesis_tag_layout();
  for (double delta : {1e-2, 1e-4, 1e-6, 1e-8, 1e-10}) {
    const RelState x(3.0, delta, 0.0);
    const RangeJacobian H = relative_range_jacobian(x, L);
    const InformationSpectrum s = information_spectrum(H, kVar);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(H) / std::sqrt(kVar));
    const Eigen::Vector3d sv = svd.singularValues();
    EXPECT_TRUE(near_rel(s.eig[0] / (sv(2) * sv(2)), 1.0, 1e-6)) << "delta = " << delta;
    EXPECT_TRUE(near_rel(s.eig[1] / (sv(1) * sv(1)), 1.0, 1e-6)) << "delta = " << delta;
  }
}

TEST(InformationSpectrum, CosAcosThirdMatchesLibm) {
  // The closed form's c = cos(acos(x) / 3) (polynomial + one Newton step) against libm: ≤ 2 ulps of
  // the libm value (itself within an ulp of the truth) on a uniform grid of [0, 1], near 1 (two
  // close small eigenvalues) and near 0 (three evenly spread eigenvalues), and exact ends.
  auto ulps = [](double a, double ref) { return std::abs(a - ref) / (std::nextafter(ref, 2.0) - ref); };
  double worst = 0.0;
  auto check = [&](double x) {
    const double ref = std::cos(std::acos(x) / 3.0), c = relsafe::verify::detail::cos_acos_third(x);
    worst = std::max(worst, ulps(c, ref));
    ASSERT_LE(ulps(c, ref), 2.0) << "x = " << x;
  };
  constexpr int n = 2'000'000;
  for (int i = 0; i <= n; ++i) check(static_cast<double>(i) / n);
  for (int k = 1; k < 60; ++k) {
    check(1.0 - std::ldexp(1.0, -k));
    check(std::ldexp(1.0, -k));
  }
  EXPECT_EQ(relsafe::verify::detail::cos_acos_third(1.0), 1.0);
  RecordProperty("worst_ulps", std::to_string(worst));
}

/// Eigenvalues of HᵀH / σ² in closed form against Eigen's iterative SelfAdjointEigenSolver (on the
/// formed matrix) and against the SVD of H / σ, on random poses and layouts and on poses close to
/// the collinear (rank-loss) set. Tolerances:
/// - vs the iterative solver, absolute, 1e-13 λ3: that solver is backward stable, so each of its
///   eigenvalues is within ≈ c·eps·‖I‖ = c·eps·λ3 of those of the formed I (Weyl), and forming I
///   from H adds ≈ m·eps·λ3 (m ≤ 16 ranges); the closed form is within a few eps·λ3 as well. So the
///   two agree to ≈ 10 eps·λ3 = 2e-15 λ3 (measured: see worst_abs), 1e-13 λ3 leaves a 50× margin.
///   A relative test of λ1 against that solver is not meaningful near rank loss: it cannot resolve
///   λ1 below eps·λ3.
/// - λ1 and λ2 vs the SVD of H / σ, relative, 1e-6 (plus 1e-15 λ3 absolute): the SVD works on H and
///   keeps σ_min accurate relative to ‖H‖ ~ √λ3, i.e. λ1 = σ_min² to ≈ 2 σ_min·eps·√λ3; this only
///   bounds the relative error by ≈ eps / √(λ1/λ3), ~1e-10 at λ1/λ3 = 1e-12, hence 1e-6 (the
///   tolerance of SmallEigenvalueAccurateNearRankLoss) with the absolute floor for the rest.
/// - the rank at the map's tolerance agrees with the SVD's count of σ² > tol·σ_max² wherever that
///   count is not within a factor 2 of the threshold, and rank < 3 exactly where the exact
///   predicate flags all four tags collinear (thesis layout).
TEST(InformationSpectrum, ClosedFormMatchesIterativeSolverOnRandomAndNearDegeneratePoses) {
  std::mt19937_64 rng(20240413);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst_abs = 0.0, worst_rel_svd = 0.0;
  auto compare = [&](const RelState& x, const TagLayout& L) {
    const RangeJacobian H = relative_range_jacobian(x, L);
    const InformationSpectrum fast = information_spectrum(H, kVar);
    const InformationSpectrum ref = symmetric_spectrum(information_matrix(x, L, kVar));
    const double scale = ref.eig[2];
    ASSERT_GT(scale, 0.0);
    for (int i = 0; i < 3; ++i) {
      const double e = std::abs(fast.eig[i] - ref.eig[i]) / scale;
      worst_abs = std::max(worst_abs, e);
      ASSERT_LE(e, 1e-13) << "eig " << i << " at " << x.transpose();
    }
    ASSERT_LE(fast.eig[0], fast.eig[1]);
    ASSERT_LE(fast.eig[1], fast.eig[2]);
    if (H.rows() < 3) return;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(H) / std::sqrt(kVar));
    const Eigen::Vector3d sv = svd.singularValues();
    for (int i = 0; i < 2; ++i) {
      const double s2 = sv(2 - i) * sv(2 - i);
      const double err = std::abs(fast.eig[i] - s2);
      ASSERT_LE(err, 1e-6 * s2 + 1e-15 * scale) << "eig " << i << " at " << x.transpose();
      if (s2 > 1e-9 * scale) worst_rel_svd = std::max(worst_rel_svd, err / s2);
    }
    const double tol = kDefaultRankTolerance, smax2 = sv(0) * sv(0);
    int svd_rank = 0;
    bool near_threshold = false;
    for (int i = 0; i < 3; ++i) {
      const double s2 = sv(i) * sv(i);
      svd_rank += s2 > tol * smax2 ? 1 : 0;
      near_threshold = near_threshold || (s2 > 0.5 * tol * smax2 && s2 < 2.0 * tol * smax2);
    }
    if (!near_threshold) {
      ASSERT_EQ(fast.rank(), svd_rank) << x.transpose();
    }
  };
  // Random poses and layouts of 1 to 8 tags per robot (1 to 64 ranges).
  for (int trial = 0; trial < 20000; ++trial) {
    const int ns = 1 + static_cast<int>(rng() % kMaxTags), no = 1 + static_cast<int>(rng() % kMaxTags);
    TagMatrix a(2, ns), b(2, no);
    for (int k = 0; k < ns; ++k) a.col(k) = Vec2(0.3 * U(rng), 0.3 * U(rng));
    for (int k = 0; k < no; ++k) b.col(k) = Vec2(0.3 * U(rng), 0.3 * U(rng));
    const double rho = 0.7 + 7.0 * std::abs(U(rng)), th = kPi * U(rng);
    compare(RelState(rho * std::cos(th), rho * std::sin(th), kPi * U(rng)), TagLayout{a, b});
  }
  // Near rank loss (thesis layout): off the collinear set by δ in position and ε in heading.
  const TagLayout L = gen::thesis_tag_layout();
  for (double d : {0.0, 1e-1, 1e-3, 1e-5, 1e-7, 1e-9, 1e-11, 1e-13}) {
    for (double e : {0.0, 1e-4, 1e-8, 1e-12}) {
      for (double px : {-6.0, -2.5, 0.9, 3.0, 7.5}) {
        for (double psi0 : {0.0, kPi}) {
          const RelState x(px, d, psi0 + e);
          compare(x, L);
          const InformationSpectrum s = information_spectrum_at(x, L, kVar);
          // Flagged all-collinear by the exact predicate (on the same rotated doubles): rank loss.
          const bool flagged = degeneracy_flags(tag_points_at(x, L)) & kAllCollinear;
          if (flagged) {
            EXPECT_LT(s.rank(), 3) << x.transpose();
          }
        }
      }
    }
  }
  RecordProperty("worst_abs", std::to_string(worst_abs));
  RecordProperty("worst_rel_svd", std::to_string(worst_rel_svd));
  std::printf(
      "closed form vs iterative: worst |diff| / lambda3 = %.3g; vs SVD (lambda > 1e-9 lambda3): worst rel = %.3g\n",
      worst_abs, worst_rel_svd);
}

TEST(InformationSpectrum, RangeVarianceFromTheNoiseModel) {
  EXPECT_DOUBLE_EQ(range_variance(NoiseModel::uniform(0.5)).value, 0.25 / 3.0);
  EXPECT_DOUBLE_EQ(range_variance(NoiseModel::gaussian(0.3)).value, 0.09);
  const RangeVariance none = range_variance(NoiseModel::none());
  EXPECT_TRUE(none.unit_fallback);
  EXPECT_EQ(none.value, 1.0);
  EXPECT_NE(none.description.find("unit variance"), std::string::npos);
}

// ---- Jacobian and the rotated-layout identity --------------------------------------------------

RC_GTEST_PROP(Information, IsGramOfTheFiniteDifferenceJacobian, ()) {
  // Shared with core's range-model test: the same central-difference checker on ranges().
  const TagLayout L = *gen::tag_layout(2, 2);
  const RelState x = *gen::relative_state_in_annulus(1.0, 6.0);
  RC_PRE(ranges(x, L).minCoeff() > 0.05);
  const Eigen::MatrixXd J =
      central_difference_jacobian([&](const RelState& s) { return Eigen::VectorXd(ranges(s, L)); }, x, 1e-6);
  const Mat3 I_fd = J.transpose() * J / kVar;
  RELSAFE_RC_CHECK(matrices_close(information_matrix(x, L, kVar), I_fd, 1e-6));
}

RC_GTEST_PROP(Information, RotatedLayoutIdentity, ()) {
  // H(p, ψ; r) = H(p, 0; R(ψ) r): what lets the map rotate the other robot's tags once per slice.
  const TagLayout L = *gen::tag_layout_any_count();
  const RelState x = *gen::relative_state_in_annulus(0.5, 6.0);
  const RangeJacobian H = relative_range_jacobian(x, L);
  const RangeJacobian H0 = relative_range_jacobian(RelState(x(0), x(1), 0.0), rotate_other_tags(L, rotation(x(2))));
  RELSAFE_RC_CHECK(matrices_close(H0, H, 1e-14));
}

TEST(RotationDegrees, ExactAtQuarterTurnsAndCloseElsewhere) {
  Mat2 minus_I;
  minus_I << -1, 0, 0, -1;
  EXPECT_TRUE(rotation_degrees(180.0) == minus_I);
  EXPECT_TRUE(rotation_degrees(-180.0) == minus_I);
  EXPECT_TRUE(rotation_degrees(0.0) == Mat2::Identity());
  EXPECT_TRUE(rotation_degrees(360.0) == Mat2::Identity());
  Mat2 q;
  q << 0, -1, 1, 0;
  EXPECT_TRUE(rotation_degrees(90.0) == q);
  EXPECT_TRUE(rotation_degrees(-270.0) == q);
  for (double d : {12.5, 45.0, 100.0, -135.0, 300.0, 1000.0})
    EXPECT_TRUE(matrices_close(rotation_degrees(d), rotation(d * kPi / 180.0), 1e-14)) << d;
}

// ---- invariances --------------------------------------------------------------------------------

RC_GTEST_PROP(Information, InvariantWhenBothRobotsRotateTogether, ()) {
  // A rigid rotation (and translation) of the pair in the world leaves x_12^1, hence the information.
  const TagLayout L = *gen::tag_layout(2, 2);
  const Pose2 a = *gen::pose(5.0), b = *gen::pose(5.0);
  RC_PRE((a.p - b.p).norm() > 0.5);
  const double th = *gen::heading();
  const Vec2 shift(*gen::symmetric_real(3.0), *gen::symmetric_real(3.0));
  const Mat2 R = rotation(th);
  const Pose2 a2{R * a.p + shift, a.psi + th}, b2{R * b.p + shift, b.psi + th};
  const RelState x = relative_state(a, b), x2 = relative_state(a2, b2);
  RELSAFE_RC_CHECK(matrices_close(information_matrix(x2, L, kVar), information_matrix(x, L, kVar), 1e-9));
}

RC_GTEST_PROP(Information, EigenvaluesInvariantUnderAChangeOfRobot1Frame, ()) {
  // The same physical configuration described in robot 1's frame turned by θ: own tags R(−θ) r_n,
  // p' = R(−θ) p, ψ' = ψ − θ (robot 2's body frame and tags unchanged). Then I' = T I Tᵀ with
  // T = blkdiag(R(−θ), 1) orthogonal: the same spectrum.
  const TagLayout L = *gen::tag_layout(2, 2);
  const RelState x = *gen::relative_state_in_annulus(1.0, 6.0);
  const double th = *gen::heading();
  const Mat2 Rm = rotation(-th);
  TagLayout L2{Rm * L.self, L.other};
  RelState x2;
  x2.head<2>() = Rm * x.head<2>();
  x2(2) = x(2) - th;
  Mat3 T = Mat3::Identity();
  T.topLeftCorner<2, 2>() = Rm;
  const Mat3 I = information_matrix(x, L, kVar), I2 = information_matrix(x2, L2, kVar);
  RELSAFE_RC_CHECK(matrices_close(I2, T * I * T.transpose(), 1e-9));
  const InformationSpectrum s = information_spectrum_at(x, L, kVar), s2 = information_spectrum_at(x2, L2, kVar);
  for (int i = 0; i < 3; ++i) RC_ASSERT(std::abs(s.eig[i] - s2.eig[i]) <= 1e-9 * std::max(1.0, s.eig[2]));
}

// ---- exact degeneracy flags ------------------------------------------------------------------------

TEST(Degeneracy, ThesisLayoutFourCollinearExactlyAtZeroAndPi) {
  // Tags at (±0.2, 0) on both robots: all four collinear iff ψ12 ∈ {0, π} and p_y = 0 (frame 1).
  const TagLayout L = gen::thesis_tag_layout();
  for (double psi : {0.0, 180.0}) {
    const TagPoints t = tag_points(Vec2(2.5, 0.0), rotate_other_tags(L, rotation_degrees(psi)));
    EXPECT_EQ(degeneracy_flags(t), kAllCollinear) << psi;
    EXPECT_EQ(spectrum_deg(L, 2.5, 0.0, psi).rank(), 1) << psi;
  }
  // Off the line, or turned: not all collinear, full rank.
  EXPECT_EQ(degeneracy_flags(tag_points(Vec2(2.5, 0.05), rotate_other_tags(L, rotation_degrees(0.0)))) & kAllCollinear,
            0);
  EXPECT_EQ(degeneracy_flags(tag_points(Vec2(2.5, 0.0), rotate_other_tags(L, rotation_degrees(30.0)))) & kAllCollinear,
            0);
  EXPECT_EQ(spectrum_deg(L, 2.5, 0.05, 0.0).rank(), 3);
  EXPECT_EQ(spectrum_deg(L, 2.5, 0.0, 30.0).rank(), 3);
}

TEST(Degeneracy, ExactNotAThreshold) {
  // q_y = the smallest positive double: a float threshold would call it collinear, the exact
  // predicate does not. And exactly 0 is collinear.
  const TagLayout L = gen::thesis_tag_layout();
  const double tiny = std::numeric_limits<double>::denorm_min();
  const TagLayout R = rotate_other_tags(L, rotation_degrees(0.0));
  EXPECT_EQ(degeneracy_flags(tag_points(Vec2(3.0, tiny), R)) & kAllCollinear, 0);
  EXPECT_EQ(degeneracy_flags(tag_points(Vec2(3.0, 0.0), R)), kAllCollinear);
}

TEST(Degeneracy, ThreeCollinearAndCoincidentNamedCases) {
  const TagLayout L = gen::thesis_tag_layout();
  // ψ = 90°: robot 2's tags at p + (0, ±0.2). p = (1, −0.2): tag 3 at (1, 0), on robot 1's line (tags 1, 2, 3).
  const DegeneracyReport r =
      classify_tag_points(tag_points(Vec2(1.0, -0.2), rotate_other_tags(L, rotation_degrees(90.0))));
  EXPECT_EQ(r.flags, kThreeCollinear);
  ASSERT_EQ(r.collinear_triples.size(), 1u);
  EXPECT_EQ(r.collinear_triples[0], (std::array<int, 3>{1, 2, 3}));
  EXPECT_EQ(spectrum_deg(L, 1.0, -0.2, 90.0).rank(), 3);  // no rank loss from three collinear tags
  // p = (0.2, 2): tags 3, 4 at (0.2, 2 ± 0.2), vertical line through tag 1 at (0.2, 0): triple (1, 3, 4).
  const DegeneracyReport r2 =
      classify_tag_points(tag_points(Vec2(0.2, 2.0), rotate_other_tags(L, rotation_degrees(90.0))));
  EXPECT_EQ(r2.flags, kThreeCollinear);
  ASSERT_EQ(r2.collinear_triples.size(), 1u);
  EXPECT_EQ(r2.collinear_triples[0], (std::array<int, 3>{1, 3, 4}));
  // ψ = 90°, p = (0.2, −0.2): tag 3 lands on tag 1.
  const DegeneracyReport c =
      classify_tag_points(tag_points(Vec2(0.2, -0.2), rotate_other_tags(L, rotation_degrees(90.0))));
  EXPECT_TRUE(c.flags & kCoincident);
  ASSERT_EQ(c.coincident_pairs.size(), 1u);
  EXPECT_EQ(c.coincident_pairs[0], (std::array<int, 2>{1, 3}));
}

TEST(Degeneracy, LabelsAndLayoutProperties) {
  EXPECT_EQ(degeneracy_label(0), "none");
  EXPECT_EQ(degeneracy_label(kAllCollinear | kCoincident), "all_collinear|coincident");
  TagMatrix one(2, 1);
  one << 0.1, 0.0;
  const LayoutDegeneracy d = layout_degeneracy(TagLayout{one, gen::thesis_tag_layout().other});
  EXPECT_TRUE(d.single_tag);
  TagMatrix three(2, 3);
  three << -0.2, 0.0, 0.2, 0.0, 0.0, 0.0;
  EXPECT_TRUE(layout_degeneracy(TagLayout{three, three}).self_collinear3);
}

TEST(Degeneracy, CollinearityWidth) {
  const TagLayout L = gen::thesis_tag_layout();
  EXPECT_EQ(collinearity_width(tag_points(Vec2(3.0, 0.0), L)), 0.0);
  const double w = collinearity_width(tag_points(Vec2(3.0, 0.1), L));  // thinnest strip: tilted, < 0.1
  EXPECT_GT(w, 0.01);
  EXPECT_LE(w, 0.1);
}

// ---- maps -------------------------------------------------------------------------------------------

MapGrid small_grid() {
  MapGrid g;
  g.x = {-3.0, 3.0, 61};
  g.y = {-3.0, 3.0, 61};
  g.psi_deg = {0.0, 315.0, 8};
  return g;
}

TEST(ObservabilityMap, RankLossExactlyAtTheCollinearPosesOfTheGrid) {
  // Thesis layout: rank < 3 exactly where all four tags are collinear (y = 0 and ψ ∈ {0°, 180°}),
  // flagged by the exact predicate, and nowhere else on the grid.
  const TagLayout L = gen::thesis_tag_layout();
  const ObservabilityMap m = compute_observability_map(L, kVar, small_grid(), {.threads = 2});
  std::size_t flagged = 0;
  for (std::size_t k = 0; k < m.lambda1.size(); ++k) {
    const RelState x = m.pose(k);
    const double psi_deg = std::round(x(2) * 180.0 / kPi);
    const bool on_line = x(1) == 0.0 && (psi_deg == 0.0 || psi_deg == 180.0);
    const bool all = m.flags[k] & kAllCollinear;
    ASSERT_EQ(all, on_line) << "x = " << x.transpose();
    if (x.head<2>().norm() > 0.0) {
      ASSERT_EQ(m.rank[k] < 3, on_line) << "x = " << x.transpose() << " rank " << int(m.rank[k]);
    }
    flagged += all ? 1 : 0;
  }
  EXPECT_EQ(flagged, 2u * 61u);
}

TEST(ObservabilityMap, SameResultForAnyThreadCount) {
  const TagLayout L = gen::thesis_tag_layout();
  const MapGrid g = parse_grid_spec("x=-2:2:41,y=-2:2:37,psi=0:330:12");
  const ObservabilityMap a = compute_observability_map(L, kVar, g, {.threads = 1});
  for (int t : {2, 3, 7}) {
    const ObservabilityMap b = compute_observability_map(L, kVar, g, {.threads = t});
    EXPECT_EQ(a.lambda1, b.lambda1);
    EXPECT_EQ(a.lambda2, b.lambda2);
    EXPECT_EQ(a.lambda3, b.lambda3);
    EXPECT_EQ(a.crlb_position, b.crlb_position);
    EXPECT_EQ(a.rank, b.rank);
    EXPECT_EQ(a.flags, b.flags);
  }
}

TEST(ObservabilityMap, CellsMatchThePointwiseFunctions) {
  TagMatrix a(2, 3), b(2, 2);
  a << 0.2, -0.1, -0.1, 0.0, 0.17, -0.17;
  b << 0.0, 0.0, 0.15, -0.15;
  const TagLayout T{a, b};
  const MapGrid g = parse_grid_spec("x=-2:2:9,y=-2:2:9,psi=-90:90:5");
  const ObservabilityMap m = compute_observability_map(T, kVar, g);
  for (std::size_t k = 0; k < m.lambda1.size(); ++k) {
    const RelState x = m.pose(k);
    const InformationSpectrum s = information_spectrum_at(x, T, kVar);
    EXPECT_TRUE(near_rel(m.lambda1[k], s.eig[0], 1e-9));
    EXPECT_TRUE(near_rel(m.lambda3[k], s.eig[2], 1e-9));
  }
}

TEST(ObservabilityMap, CellsAreThePointwiseSpectrumOnTheSliceLayoutBitForBit) {
  // The map's vectorized row kernel (one loop over a row's cells, wider vectors where the CPU has
  // them) against information_spectrum_at on the slice's rotated layout, cell by cell and to the last
  // bit — for the range counts the kernel unrolls (2, 3, 4, 6, 9, 36 and 64) and for the generic path
  // (18 and 7 ranges), on grids through coincident tags (a zero range: a zero Jacobian row) and collinear
  // rows. 36 ranges: six antennas per robot on a hexagon of radius 0.16 m.
  TagMatrix one(2, 1), two(2, 2), three(2, 3);
  one << 0.0, 0.0;
  two << 0.2, -0.2, 0.0, 0.0;
  three << 0.2, -0.1, -0.1, 0.0, 0.17, -0.17;
  const TagMatrix hex = gen::regular_polygon_tags(6, 0.16), oct = gen::regular_polygon_tags(8, 0.2, 0.1);
  const TagMatrix seven = gen::regular_polygon_tags(7, 0.2);
  const MapGrid g = parse_grid_spec("x=-0.4:0.4:17,y=-0.2:0.2:9,psi=0:330:12");  // x = ±0.4, y = 0: coincidences
  const std::vector<TagLayout> layouts{TagLayout{two, one},   TagLayout{three, one}, gen::thesis_tag_layout(),
                                       TagLayout{three, two}, TagLayout{two, three}, TagLayout{three, three},
                                       TagLayout{hex, hex},   TagLayout{hex, three}, TagLayout{oct, oct},
                                       TagLayout{seven, one}};
  std::size_t cells = 0, zero_rows = 0;
  for (const TagLayout& L : layouts) {
    const ObservabilityMap m = compute_observability_map(L, kVar, g, {.threads = 2});
    for (std::size_t k = 0; k < m.lambda1.size(); ++k) {
      const RelState x = m.pose(k);
      const TagLayout R = rotate_other_tags(L, rotation_degrees(std::round(x(2) * 180.0 / kPi)));
      const InformationSpectrum s = information_spectrum_at(RelState(x(0), x(1), 0.0), R, kVar);
      ASSERT_EQ(m.lambda1[k], s.eig[0]) << "layout " << L.num_ranges() << " ranges, x = " << x.transpose();
      ASSERT_EQ(m.lambda2[k], s.eig[1]) << "layout " << L.num_ranges() << " ranges, x = " << x.transpose();
      ASSERT_EQ(m.lambda3[k], s.eig[2]) << "layout " << L.num_ranges() << " ranges, x = " << x.transpose();
      ASSERT_EQ(m.crlb_position[k], s.crlb_position) << "layout " << L.num_ranges() << " ranges, x = " << x.transpose();
      ASSERT_EQ(m.rank[k], s.rank(m.rank_tolerance));
      const RangeJacobian H = relative_range_jacobian(RelState(x(0), x(1), 0.0), R);
      zero_rows += (H.rowwise().squaredNorm().array() == 0.0).count();
      ++cells;
    }
  }
  EXPECT_EQ(cells, layouts.size() * g.size());
  EXPECT_GT(zero_rows, 0u);  // the grid does reach zero ranges
}

TEST(ObservabilityMap, FlagsMatchTheGenericClassification) {
  // The map's per-slice classifier against classify_tag_points on the same coordinates, on grids
  // that hit every kind (thesis layout: collinear rows, three-collinear lines at ±0.2, coincidences).
  TagMatrix three(2, 3);
  three << 0.2, -0.2, 0.0, 0.0, 0.0, 0.2;  // not collinear
  TagMatrix col3(2, 3);
  col3 << 0.2, -0.2, 0.0, 0.0, 0.0, 0.0;  // collinear own tags
  const MapGrid g = parse_grid_spec("x=-1:1:41,y=-1:1:41,psi=0:270:4");
  std::size_t seen[8] = {};
  for (const TagLayout& L : {gen::thesis_tag_layout(), TagLayout{three, gen::thesis_tag_layout().other},
                             TagLayout{gen::thesis_tag_layout().self, three}, TagLayout{col3, col3}}) {
    const ObservabilityMap m = compute_observability_map(L, kVar, g);
    for (std::size_t k = 0; k < m.flags.size(); ++k) {
      const RelState x = m.pose(k);
      const TagLayout R = rotate_other_tags(L, rotation_degrees(std::round(x(2) * 180.0 / kPi)));
      const DegeneracyReport rep = classify_tag_points(tag_points(x.head<2>(), R));
      ASSERT_EQ(m.flags[k], rep.flags) << "x = " << x.transpose();
      ++seen[m.flags[k]];
    }
  }
  EXPECT_GT(seen[kAllCollinear], 0u);
  EXPECT_GT(seen[kAllCollinear | kCoincident], 0u);
  EXPECT_GT(seen[kThreeCollinear], 0u);
  EXPECT_GT(seen[kThreeCollinear | kCoincident] + seen[kCoincident], 0u);
  EXPECT_GT(seen[kNoDegeneracy], 0u);
}

TEST(ObservabilityMap, WorstOverHeadingAndStatistics) {
  const TagLayout L = gen::thesis_tag_layout();
  const ObservabilityMap m = compute_observability_map(L, kVar, small_grid());
  const WorstOverHeading w = worst_over_heading(m);
  ASSERT_EQ(w.lambda1.size(), 61u * 61u);
  // Row y = 0 (j = 30) is collinear at ψ = 0: worst λ1 = 0 and the flag survives the union.
  EXPECT_EQ(w.lambda1[30 * 61 + 50], 0.0);
  EXPECT_TRUE(w.flags[30 * 61 + 50] & kAllCollinear);
  EXPECT_EQ(w.rank[30 * 61 + 50], 1);
  const MapStatistics st = map_statistics(m, 1.0, 3.0);
  EXPECT_GT(st.cells, 0u);
  EXPECT_EQ(st.min_lambda1, 0.0);
  EXPECT_GT(st.all_collinear, 0u);
  EXPECT_EQ(st.rank_deficient, st.all_collinear);
  // Per heading slice: the slices partition the cells, and the worst slice attains the map's minimum.
  std::size_t cells = 0, deficient = 0;
  double lmin = std::numeric_limits<double>::infinity();
  for (int s = 0; s < m.grid.psi_deg.n; ++s) {
    const MapStatistics sl = map_statistics(m, 1.0, 3.0, s);
    cells += sl.cells;
    deficient += sl.rank_deficient;
    lmin = std::min(lmin, sl.min_lambda1);
    EXPECT_EQ(sl.argmin / (61u * 61u), static_cast<std::size_t>(s));
  }
  EXPECT_EQ(cells, st.cells);
  EXPECT_EQ(deficient, st.rank_deficient);
  EXPECT_EQ(lmin, st.min_lambda1);
}

TEST(ObservabilityMap, SingleTagRobotNeverHasFullRank) {
  TagMatrix one(2, 1);
  one << 0.0, 0.0;
  const ObservabilityMap m = compute_observability_map(TagLayout{gen::thesis_tag_layout().self, one}, kVar,
                                                       parse_grid_spec("x=1:3:5,y=-1:1:5,psi=0:90:4"));
  for (auto r : m.rank) EXPECT_LE(r, 2);
}

// ---- grid specs ----------------------------------------------------------------------------------

TEST(GridSpec, ParsesAndRoundTrips) {
  const MapGrid g = parse_grid_spec("x=-1:1:3, psi=90");
  EXPECT_EQ(g.x.n, 3);
  EXPECT_EQ(g.x.at(1), 0.0);
  EXPECT_EQ(g.psi_deg.n, 1);
  EXPECT_EQ(g.psi_deg.at(0), 90.0);
  EXPECT_EQ(g.y.n, MapGrid{}.y.n);  // default kept
  const MapGrid h = parse_grid_spec(format_grid_spec(g));
  EXPECT_EQ(h.x.lo, g.x.lo);
  EXPECT_EQ(h.x.n, g.x.n);
  EXPECT_EQ(h.psi_deg.lo, 90.0);
  // Even spacing with exact end points and midpoint.
  const GridAxis a{-4.0, 4.0, 161};
  EXPECT_EQ(a.at(0), -4.0);
  EXPECT_EQ(a.at(80), 0.0);
  EXPECT_EQ(a.at(160), 4.0);
  EXPECT_EQ(a.at(84), 0.2);
}

void expect_grid_error(const std::string& spec, const std::string& key, const std::string& text) {
  try {
    parse_grid_spec(spec);
    ADD_FAILURE() << "no error for '" << spec << "'";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "--grid");
    EXPECT_EQ(e.key(), key) << spec;
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(GridSpec, BadSpecsNameTheAxisAndTheExpectation) {
  expect_grid_error("z=0:1:3", "z", "axis name x, y or psi");
  expect_grid_error("x=0:1", "x", "LO:HI:N");
  expect_grid_error("x=1:0:3", "x", "LO <= HI");
  expect_grid_error("x=0:1:0", "x", "number of points");
  expect_grid_error("x=0:1:2.5", "x", "LO:HI:N");
  expect_grid_error("x=a:1:3", "x", "LO:HI:N");
  expect_grid_error("x=0:0:3", "x", "LO < HI");
  expect_grid_error("x=0:1:3,x=0:1:3", "x", "at most once");
  expect_grid_error("x=-1:1:20001,y=-1:1:20001", "", "at most");
  expect_grid_error("x0:1:3", "", "AXIS=LO:HI:N");
}

// ---- Gramian ------------------------------------------------------------------------------------

std::vector<TrajectoryStep> straight_run(const RelState& x0, const Twist2& u_self, const Twist2& u_other, int n,
                                         double Ts) {
  // Integrates (3.4) with Euler steps, the model the Gramian linearizes.
  std::vector<TrajectoryStep> traj;
  RelState x = x0;
  for (int k = 0; k < n; ++k) {
    traj.push_back({x, u_self, u_other});
    x += Ts * relative_dynamics(x, u_self, u_other);
  }
  return traj;
}

TEST(Gramian, WithoutMotionItIsNTimesTheSnapshot) {
  const TagLayout L = gen::thesis_tag_layout();
  const RelState x(1.5, 2.0, 0.3);
  const auto traj = straight_run(x, {}, {}, 10, 0.25);
  const Mat3 W = observability_gramian(traj, L, kVar, 0.25);
  EXPECT_TRUE(matrices_close(W, 10.0 * information_matrix(x, L, kVar), 1e-12));
}

TEST(Gramian, MotionRestoresWhatTheCollinearSnapshotLacks) {
  // Collinear start (rank 1 snapshot). Robot 1 turning (ω1 ≠ 0) rotates p off the line; robot 2
  // driving sideways moves it off the line: the window recovers full rank.
  const TagLayout L = gen::thesis_tag_layout();
  const RelState x(2.0, 0.0, 0.0);
  ASSERT_EQ(information_spectrum_at(x, L, kVar).rank(), 1);
  const auto turn = straight_run(x, Twist2{Vec2::Zero(), 0.15}, Twist2{}, 20, 0.25);
  const InformationSpectrum s = symmetric_spectrum(observability_gramian(turn, L, kVar, 0.25));
  EXPECT_EQ(s.rank(), 3);
  const auto side = straight_run(x, Twist2{}, Twist2{Vec2(0.0, 0.3), 0.0}, 20, 0.25);
  EXPECT_EQ(symmetric_spectrum(observability_gramian(side, L, kVar, 0.25)).rank(), 3);
}

TEST(Gramian, MotionAlongTheDegenerateLineRestoresNothing) {
  // Robot 2 driving along the common line keeps every tag on it: H_k Φ_k only ever sees x.
  const TagLayout L = gen::thesis_tag_layout();
  const auto along = straight_run(RelState(2.0, 0.0, 0.0), Twist2{}, Twist2{Vec2(0.3, 0.0), 0.0}, 20, 0.25);
  const InformationSpectrum s = symmetric_spectrum(observability_gramian(along, L, kVar, 0.25));
  EXPECT_EQ(s.rank(), 1);
}

TEST(Gramian, SlidingWindowsAndPoorRuns) {
  const TagLayout L = gen::thesis_tag_layout();
  // Parked collinear for 10 steps, then robot 2 moves sideways for 30 steps.
  std::vector<TrajectoryStep> traj = straight_run(RelState(2.0, 0.0, 0.0), {}, {}, 10, 0.25);
  const auto move = straight_run(traj.back().x, Twist2{}, Twist2{Vec2(0.0, 0.4), 0.0}, 30, 0.25);
  traj.back().u_other = move.front().u_other;
  traj.insert(traj.end(), move.begin() + 1, move.end());
  GramianOptions go;
  go.window = 5;
  go.Ts = 0.25;
  const auto samples = sliding_observability_gramian(traj, L, kVar, go);
  ASSERT_EQ(samples.size(), traj.size() - 4);
  EXPECT_EQ(samples.front().k, 4);
  EXPECT_EQ(samples.front().gramian_rank, 1);
  EXPECT_EQ(samples.back().gramian_rank, 3);
  const auto poor = poor_windows(samples, 1.0, go);
  ASSERT_GE(poor.size(), 1u);
  EXPECT_EQ(poor.front().k_first, 4);
  EXPECT_DOUBLE_EQ(poor.front().t_from, 0.0);
  EXPECT_EQ(poor.front().min_lambda, 0.0);
  EXPECT_TRUE(poor_windows(samples, -1.0, go).empty());

  // The run summary counts what the samples say; "near" is the distance of the window's closest step.
  const GramianRunSummary all_near = summarize_gramian_run(samples, 1.0, 100.0, go);
  EXPECT_EQ(all_near.windows, samples.size());
  int poor_count = 0, deficient = 0, restored = 0;
  for (const auto& smp : samples) {
    poor_count += smp.gramian.lambda_min() < 1.0 ? 1 : 0;
    deficient += smp.snapshot_rank < 3 ? 1 : 0;
    restored += (smp.snapshot_rank < 3 && smp.gramian_rank == 3) ? 1 : 0;
  }
  EXPECT_GT(poor_count, 0);
  EXPECT_EQ(all_near.poor_windows, poor_count);
  EXPECT_EQ(all_near.poor_windows_near, poor_count);
  EXPECT_EQ(all_near.snapshot_rank_deficient_steps, deficient);
  EXPECT_EQ(all_near.restored_by_motion_steps, restored);
  EXPECT_EQ(all_near.min_lambda_min, 0.0);
  EXPECT_EQ(all_near.poor.size(), poor.size());
  EXPECT_EQ(summarize_gramian_run(samples, 1.0, 0.5, go).poor_windows_near, 0);  // every window stays ≥ 2 m apart
  EXPECT_EQ(summarize_gramian_run({}, 1.0, 1.0, go).min_lambda_min, std::numeric_limits<double>::infinity());
}

}  // namespace
