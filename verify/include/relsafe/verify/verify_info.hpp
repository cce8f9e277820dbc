#pragma once
/// @file verify_info.hpp
/// Versions of the solver and exact-arithmetic libraries the verify layer was built with (reported
/// in JSON outputs so a result can be traced to its tools).
#include <string>

namespace relsafe::verify {

/// e.g. "CGAL 5.5.1, NLopt 2.7.1, Ipopt 3.11.9"
std::string backend_versions();

}  // namespace relsafe::verify
