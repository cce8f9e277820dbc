#pragma once
// The mirror-twin section of `relsafe observability` (docs/trust.md): twin-distance and separation-time
// maps of the parameter set's layout, their files, figures and JSON. Verify layer (twin_maps.hpp).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "relsafe/sim/params.hpp"
#include "relsafe/verify/observability.hpp"
#include "relsafe/verify/twin_maps.hpp"

namespace relsafe::cli {

struct TwinSectionOptions {
  verify::TwinMotion motion{};
  int max_points = 41;  ///< the separation map uses the grid thinned to this many x and y points
};

/// Parses --twin-motion "vx,vy,omega" (the estimating robot's body twist) or "vx,vy,omega,vx2,vy2,omega2"
/// (both robots), m/s and rad/s. Throws InputError.
verify::TwinMotion parse_twin_motion(const std::string& spec);

// nlohmann::json's destructor may allocate (it flattens nested values onto a stack): out of memory there ends the
// program, as it would anywhere else.
struct TwinSection {  // NOLINT(bugprone-exception-escape)
  nlohmann::json json;
  std::vector<std::string> figures;
  std::string summary;  ///< lines for the terminal
};

/// Computes the maps on `grid` (twin distance) and on its thinned copy (separation time), writes
/// twin_grid.csv, twin_separation.csv, twin_worst_distance.csv, twin_worst_separation.csv and, with
/// `plots`, twin_distance.png and twin_separation.png into `dir`.
TwinSection write_twin_section(const std::filesystem::path& dir, const ParameterSet& ps, const verify::MapGrid& grid,
                               double range_variance, int threads, bool plots, const TwinSectionOptions& opt);

}  // namespace relsafe::cli
