#pragma once
/// @file sensor_geometry.hpp
/// Tag layouts compared and attacked with the EKF's own measurement Jacobian (4.28):
///
/// - layout sets (YAML files, format in docs/observability.md "Layout files"), scored side by side from
///   their observability maps over the analysis region 2R ≤ ‖p‖ ≤ rho_max;
/// - the adversarial sensor-geometry search: NLopt local searches (LN_COBYLA, derivative-free, with
///   inequality constraints) from seeded random starts, over the relative pose — and, optionally, the
///   tag positions on both bodies — for the configurations that make the snapshot information
///   Hᵀ V⁻¹ H least informative (smallest λ_min). Starts are drawn from relsafe::Rng streams
///   run_seed(seed, k), each start is independent, and the witnesses are merged in start order: the
///   result depends on the seed only, never on the thread count.
///
/// The layout comparison and the search share one objective, `information_objective`.
#include <cstdint>
#include <string>
#include <vector>

#include "relsafe/core/range_model.hpp"
#include "relsafe/verify/degeneracy.hpp"
#include "relsafe/verify/deadline.hpp"
#include "relsafe/verify/observability.hpp"

namespace relsafe::verify {

struct NamedLayout {
  std::string name;
  std::string description;
  TagLayout layout;  ///< self = robot 1's tags (tags1), other = robot 2's (tags2)
};

struct LayoutSet {
  std::string name;
  std::string source;
  std::vector<NamedLayout> layouts;
};

/// Loads a layout file. Throws InputError(file, key, expected) on any problem (missing or unknown key,
/// not 1..kMaxTags tags, repeated tag on one robot, duplicate layout name, ...).
LayoutSet load_layout_set(const std::string& path);
/// Parses layout-file text; `source` names it in messages.
LayoutSet parse_layout_set(const std::string& yaml_text, const std::string& source);

/// The objective shared by the comparison and the search: λ_min of Hᵀ V⁻¹ H at x (m⁻² / rad⁻² mixed).
double information_objective(const RelState& x, const TagLayout& layout, double range_variance);

// ---------------------------------------------------------------------------------------------
// Adversarial search

struct GeometrySearchOptions {
  bool search_layout = false;         ///< false: the layout is fixed, only the pose is searched
  int tags_self = 2, tags_other = 2;  ///< tag counts when the layout is searched
  double reach = 0.25;                ///< searched tags lie within this distance of their body origin (m)
  double min_separation = 0.1;        ///< between two tags of one robot, when the layout is searched (m)
  double r_min = 1.0;                 ///< relative distance range ‖p‖ ∈ [r_min, r_max] (use 2R and rho_max)
  double r_max = 8.0;
  double collinearity_margin = 0.0;  ///< when > 0: only configurations whose tags span a strip at least this wide (m)
  int starts = 64;                   ///< seeded random starts
  /// Extra starts tried first (in order), e.g. the worst cells of a map: their poses, with the layout
  /// fixed or, when the layout is searched, with the first random layout draw of that start.
  std::vector<RelState> initial_poses;
  int evaluations_per_start = 2000;
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0: hardware concurrency; the result does not depend on it
  int keep = 5;     ///< distinct witnesses reported
  double rank_tolerance = kDefaultRankTolerance;
  /// Wall-clock safety net (deadline.hpp; none by default): no start begins after it, and a running
  /// start stops at it (NLopt's maxtime). The starts decide the result; this only bounds the time.
  Deadline deadline;
};

struct GeometryWitness {
  int start = 0;  ///< index of the start that found it (initial poses first, then random starts)
  TagLayout layout;
  RelState pose = RelState::Zero();  ///< ψ in rad
  InformationSpectrum spectrum;
  int rank = 0;
  double objective = 0.0;  ///< λ_min
  std::uint8_t flags = 0;  ///< exact DegeneracyFlag bits at the witness's double coordinates
  double collinearity_width = 0.0;
  bool feasible = true;  ///< satisfies every constraint (to 1e-9)
};

struct GeometrySearchResult {
  GeometrySearchOptions options;
  std::string algorithm;  ///< e.g. "NLopt LN_COBYLA multistart"
  long long evaluations = 0;
  std::vector<GeometryWitness> best;  ///< distinct witnesses, least informative first
  int starts_run = 0;                 ///< starts begun (all of them unless the time budget stopped the search)
  std::string stopped_by = kStoppedByEvaluations;  ///< or kStoppedByTime
};

/// Searches for the least informative configurations. `layout` is the fixed layout (search_layout =
/// false) or ignored (search_layout = true: the tags are searched within `reach`). Throws
/// std::invalid_argument on inconsistent options (r_min > r_max, reach ≤ 0, ...).
GeometrySearchResult search_sensor_geometry(const TagLayout& layout, double range_variance,
                                            const GeometrySearchOptions& opt);

// ---------------------------------------------------------------------------------------------
// Layout comparison

struct LayoutScore {
  NamedLayout layout;
  LayoutDegeneracy structural;
  MapStatistics stats;                                    ///< over 2R ≤ ‖p‖ ≤ rho_max on the grid
  GeometryWitness adversarial;                            ///< least informative pose found by the search (fixed layout)
  std::string search_stopped_by = kStoppedByEvaluations;  ///< of that search (GeometrySearchResult::stopped_by)
};

struct LayoutComparisonOptions {
  MapGrid grid;
  double r_min = 1.0, r_max = 8.0;  ///< analysis region (2R, rho_max)
  MapOptions map;
  GeometrySearchOptions search;  ///< search_layout is forced false; r_min, r_max taken from above
};

/// Scores every layout of the set (map statistics and the adversarial pose search, started from the
/// map's worst cells and from seeded random poses) with the same range variance. `maps`, when given, receives each layout's map (for figures).
std::vector<LayoutScore> compare_layouts(const LayoutSet& set, double range_variance,
                                         const LayoutComparisonOptions& opt,
                                         std::vector<ObservabilityMap>* maps = nullptr);

}  // namespace relsafe::verify
