#pragma once
/// @file degeneracy.hpp
/// Exact classification of the tag geometry at a relative pose: all tags collinear, three tags
/// collinear, coincident tags. Every tag is expressed in robot 1's frame as doubles — own tags r_n,
/// the other robot's tags q_m = p + R(ψ) r_m — and the decisions are CGAL's exact predicates
/// (CGAL::orientation / CGAL::collinear of the Exact_predicates_inexact_constructions_kernel) on those
/// doubles: exact for the computed coordinates, no float threshold. (A configuration that is collinear
/// in real numbers may have computed coordinates that are not; at ψ ∈ {0°, 90°, 180°, 270°} from
/// rotation_degrees the rotated coordinates are exact.)
///
/// What the kinds mean for the snapshot information Hᵀ V⁻¹ H (docs/observability.md):
/// - all_collinear: every tag on one line. With two tags on each robot this is the only way the
///   snapshot loses rank (an infinitesimal rotation of robot 2 about a point of the line, or a slide
///   along it, leaves every range unchanged to first order).
/// - three_collinear: some triple of distinct tags from both robots on one line, not all tags. No rank
///   loss by itself (with two tags per robot the Jacobian stays full rank).
/// - coincident: an own tag and an other-robot tag at the same point: a zero range, whose Jacobian row
///   is undefined (core sets it to zero). The robots then overlap (inside 2R for any sane layout).
///
/// Tag numbers follow the thesis: own tags n = 1..N_self, the other robot's m = N_self+1..N_self+N_other.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "relsafe/core/range_model.hpp"

namespace relsafe::verify {

enum DegeneracyFlag : std::uint8_t {
  kNoDegeneracy = 0,
  kAllCollinear = 1,
  kThreeCollinear = 2,
  kCoincident = 4,
};

/// "all_collinear", "three_collinear", "coincident" for the bits set, in that order.
std::vector<std::string> degeneracy_kinds(std::uint8_t flags);
/// "none" or the kinds joined by '|'.
std::string degeneracy_label(std::uint8_t flags);

/// All tags in robot 1's frame: own tags first, then the other robot's q_m = p + R r_m.
struct TagPoints {
  std::array<Vec2, 2 * kMaxTags> pt{};
  int n_self = 0;
  int n_other = 0;
  int size() const { return n_self + n_other; }
};

/// q_m = p + (R r_m) with R r_m = `rotated_other` columns (as rotate_other_tags gives them): the same
/// double operations as relative_range_jacobian at (p, 0) on the rotated layout.
TagPoints tag_points(const Vec2& p, const TagLayout& rotated_layout);
/// Tag points at a relative state x = (p, ψ in rad): the other robot's tags rotated by core's rotation(ψ).
TagPoints tag_points_at(const RelState& x, const TagLayout& layout);

/// Bits of DegeneracyFlag for the points (triples and pairs mixing both robots; see the file comment).
std::uint8_t degeneracy_flags(const TagPoints& t);

struct DegeneracyReport {
  std::uint8_t flags = kNoDegeneracy;
  std::vector<std::array<int, 3>> collinear_triples;  ///< 1-based tag numbers, mixed triples of distinct points
  std::vector<std::array<int, 2>> coincident_pairs;   ///< (own n, other m), 1-based
};
DegeneracyReport classify_tag_points(const TagPoints& t);

/// Width (m) of the thinnest strip containing all the tag points: 0 exactly when all are collinear
/// (computed in floating point — a distance to degeneracy, not a predicate).
double collinearity_width(const TagPoints& t);

/// Properties of a layout that hold at every pose (reported once, not per pose).
struct LayoutDegeneracy {
  bool single_tag = false;        ///< a robot with one tag: the snapshot never has full rank
  bool self_collinear3 = false;   ///< three or more own tags collinear (exact)
  bool other_collinear3 = false;  ///< three or more of the other robot's tags collinear (exact, body frame)
  std::vector<std::string> notes;
};
LayoutDegeneracy layout_degeneracy(const TagLayout& layout);

}  // namespace relsafe::verify
