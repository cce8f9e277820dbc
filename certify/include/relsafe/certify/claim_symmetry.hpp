#pragma once
/// @file claim_symmetry.hpp
/// The symmetry reduction of an everywhere claim's domain (docs/certify.md, "Symmetry"), header-only so
/// that the prover and the proof checker read the same list and the same rule.
///
/// A claim on kOrthogonallyInvariantClaims is built from norms and dot products of p̂, e and v only (and
/// constants), so for every orthogonal Q its hypotheses and conclusion take the same values at
/// (Qp̂, Qe, Qv) as at (p̂, e, v). When the claim's coordinate box is also mapped onto itself by every Q of
/// a group G, a point whose p̂ lies outside a fundamental region of G is mapped into it with the same
/// values: the claim holds on the whole box iff it holds where p̂ lies in that region, and the largest
/// violation is the same. Implemented: G = {diag(±1, ±1)}, the region the quadrant p̂_x, p̂_y ≥ 0, which maps
/// the box onto itself exactly when U_ad = [lo_x, hi_x] × [lo_y, hi_y] has lo = −hi on both axes (the
/// positions' [−ρ_max, ρ_max]², the errors' [−r, r]² and [−k_b, k_b]² always are); and the square's 8
/// symmetries (with the swap x ↔ y), the region the wedge 0 ≤ p̂_y ≤ p̂_x, when U_ad is moreover a square.
#include <array>
#include <optional>
#include <string_view>

#include "relsafe/verify/claim_functions.hpp"

namespace relsafe::certify {

enum class ClaimSymmetry {
  none,    ///< the whole domain
  axes,    ///< U_ad symmetric under diag(±1, ±1): p̂ in the quadrant p̂_x, p̂_y ≥ 0
  square,  ///< U_ad a square [−a, a]², symmetric under its 8 symmetries: p̂ in the wedge 0 ≤ p̂_y ≤ p̂_x
  /// U_ad relaxed to [−k_b, k_b]² (v in the k_b ball: a stronger claim, for any U_ad), invariant under every
  /// orthogonal map: p̂ on the ray p̂_x ≥ 0, p̂_y = 0, and e_y ≥ 0
  rotations,
};

/// "none", "axes", "square": the proof file's `symmetry`.
inline std::string_view symmetry_name(ClaimSymmetry s) {
  switch (s) {
    case ClaimSymmetry::axes: return "axes";
    case ClaimSymmetry::square: return "square";
    case ClaimSymmetry::rotations: return "rotations";
    case ClaimSymmetry::none: break;
  }
  return "none";
}
inline std::optional<ClaimSymmetry> symmetry_from_name(std::string_view name) {
  for (ClaimSymmetry s : {ClaimSymmetry::none, ClaimSymmetry::axes, ClaimSymmetry::square, ClaimSymmetry::rotations})
    if (name == symmetry_name(s)) return s;
  return std::nullopt;
}

/// The claims whose every hypothesis and conclusion is a function of ‖p̂‖², ‖e‖², ‖p̂ + e‖², ‖v‖², p̂ᵀv and
/// (p̂ + e)ᵀv (prop1's b through √‖p̂‖²), whatever their constants and options (truth_in_safe_set, the share
/// lemma's conclusion): the everywhere forms (claim_functions.hpp, evaluate_everywhere_claim). Each entry
/// is justified in docs/certify.md and tested at random instances and every Q of the group in exact
/// arithmetic (tests/certify/symmetry_test.cpp).
inline constexpr std::array<verify::ClaimId, 7> kOrthogonallyInvariantClaims{{
    verify::ClaimId::cor1_everywhere,
    verify::ClaimId::prop1_everywhere,
    verify::ClaimId::prop2_everywhere,
    verify::ClaimId::thm5_everywhere,
    verify::ClaimId::thm6_everywhere,
    verify::ClaimId::thm5_decay_everywhere,
    verify::ClaimId::centralized_everywhere,
}};

inline bool orthogonally_invariant(verify::ClaimId id) {
  for (verify::ClaimId c : kOrthogonallyInvariantClaims)
    if (c == id) return true;
  return false;
}

/// Whether G = {diag(±1, ±1)} maps the velocity box [lo_x, hi_x] × [lo_y, hi_y] onto itself: lo = −hi on
/// both axes, compared exactly in T.
template <class T>
bool box_symmetric_about_axes(const T& lo_x, const T& hi_x, const T& lo_y, const T& hi_y) {
  return lo_x == -hi_x && lo_y == -hi_y;
}

/// Whether the swap x ↔ y maps it onto itself as well: a square box, lo_x = lo_y and hi_x = hi_y.
template <class T>
bool box_symmetric_under_swap(const T& lo_x, const T& hi_x, const T& lo_y, const T& hi_y) {
  return lo_x == lo_y && hi_x == hi_y;
}

/// Whether the group of `s` maps the velocity box onto itself, compared exactly in T.
template <class T>
bool box_invariant(ClaimSymmetry s, const T& lo_x, const T& hi_x, const T& lo_y, const T& hi_y) {
  switch (s) {
    case ClaimSymmetry::none: return true;
    case ClaimSymmetry::axes: return box_symmetric_about_axes(lo_x, hi_x, lo_y, hi_y);
    case ClaimSymmetry::square:
      return box_symmetric_about_axes(lo_x, hi_x, lo_y, hi_y) && box_symmetric_under_swap(lo_x, hi_x, lo_y, hi_y);
    case ClaimSymmetry::rotations: return true;  // U_ad is replaced by [−k_b, k_b]² (relaxes_input_box)
  }
  return false;
}

/// Whether the reduction proves the claim with U_ad replaced by [−k_b, k_b]²: v then ranges over the k_b ball
/// (the hypothesis ‖v‖ ≤ k_b), a superset of U_ad ∩ ball, so that claim implies the claim for the set's U_ad.
inline bool relaxes_input_box(ClaimSymmetry s) { return s == ClaimSymmetry::rotations; }

/// The reduction the prover may use for claim `id` with U_ad = [lo_x, hi_x] × [lo_y, hi_y]: the largest
/// group that maps U_ad onto itself (square, then axes) for a listed claim, else none (the whole domain).
template <class T>
ClaimSymmetry claim_symmetry(verify::ClaimId id, const T& lo_x, const T& hi_x, const T& lo_y, const T& hi_y) {
  if (!orthogonally_invariant(id)) return ClaimSymmetry::none;
  for (ClaimSymmetry s : {ClaimSymmetry::square, ClaimSymmetry::axes})
    if (box_invariant(s, lo_x, hi_x, lo_y, hi_y)) return s;
  return ClaimSymmetry::none;
}

/// The coordinates of p̂ in an everywhere claim's coordinates (verify::claim_domain: [p̂, e, v]).
inline constexpr int kPositionX = 0, kPositionY = 1;

inline constexpr int kErrorY = 3;

/// The box that holds the fundamental region of `s` (lo, hi: the claim's bounds, [p̂, e, ...]): p̂_x, p̂_y ≥ 0
/// for axes and square (for square the region is the part of it where add_symmetry_hypothesis holds); for
/// rotations p̂_x ≥ 0, p̂_y = 0 (a rotation takes p̂ to (‖p̂‖, 0)) and e_y ≥ 0 (then the reflection y → −y,
/// which fixes that p̂).
template <class T, class Range>
void reduce_domain(ClaimSymmetry s, Range& lo, Range& hi) {
  if (s == ClaimSymmetry::none) return;
  lo[kPositionX] = T(0);
  lo[kPositionY] = T(0);
  if (s != ClaimSymmetry::rotations) return;
  hi[kPositionY] = T(0);
  lo[kErrorY] = T(0);
}

/// `square`: the wedge p̂_y ≤ p̂_x as one more hypothesis of the claim on the quadrant (appended after the
/// claim's own, so that a box above the diagonal is discharged by it); nothing for the other groups.
template <class T>
void add_symmetry_hypothesis(verify::ClaimValues<T>& out, ClaimSymmetry s, const T* x) {
  if (s == ClaimSymmetry::square)
    out.hypothesis("p_hat_y <= p_hat_x (the wedge: U_ad symmetric under the square's 8 symmetries)", x[kPositionY],
                   x[kPositionX]);
}

/// The region in a few words (check-proof's output): "" for none.
inline std::string_view symmetry_region_text(ClaimSymmetry s) {
  switch (s) {
    case ClaimSymmetry::axes: return "over the quadrant, U_ad symmetric under diag(+-1, +-1)";
    case ClaimSymmetry::square: return "over the wedge, U_ad symmetric under the square's 8 symmetries";
    case ClaimSymmetry::rotations: return "over the ray p_hat = (r, 0), v relaxed to the kb ball";
    case ClaimSymmetry::none: break;
  }
  return "";
}

/// The certificate's words for the reduction.
inline std::string_view symmetry_method_text(ClaimSymmetry s) {
  switch (s) {
    case ClaimSymmetry::axes:
      return "branch and bound over the quadrant p_hat_x, p_hat_y >= 0 (U_ad symmetric under diag(+-1, +-1); the "
             "claim is invariant under orthogonal maps of p_hat, e, v)";
    case ClaimSymmetry::square:
      return "branch and bound over the wedge 0 <= p_hat_y <= p_hat_x (U_ad symmetric under the square's 8 "
             "symmetries, diag(+-1, +-1) and the swap x <-> y; the claim is invariant under orthogonal maps of p_hat, "
             "e, v)";
    case ClaimSymmetry::rotations:
      return "branch and bound over the ray p_hat = (r, 0), r >= 0, with e_y >= 0 and v relaxed to the kb ball (a "
             "stronger claim than for U_ad; invariant under every orthogonal map of p_hat, e, v)";
    case ClaimSymmetry::none: break;
  }
  return "";
}

}  // namespace relsafe::certify
