#pragma once
// Shared by the sweep's sources: how a cell's values reach the base file's loader.
#include <optional>
#include <string>
#include <vector>

#include "relsafe/certify/sweep.hpp"
#include "relsafe/sim/params.hpp"
#include "relsafe/sim/scenario.hpp"

namespace relsafe::certify::detail {

/// "key=value", or "key=[value, value]" for a pair key (both robots take the swept value).
std::string override_text(const std::string& key, double value, bool pair);
/// The base file loaded with `overrides` (a scenario base also fills `scenario` when not null).
ParameterSet load_cell_parameters(const SweepSpec& spec, const std::vector<std::string>& overrides,
                                  std::optional<Scenario>* scenario);

}  // namespace relsafe::certify::detail
