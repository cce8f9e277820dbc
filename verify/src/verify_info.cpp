#include "relsafe/verify/verify_info.hpp"

#include <CGAL/version.h>
#include <fmt/format.h>
#include <nlopt.h>

namespace relsafe::verify {

std::string backend_versions() {
  int major = 0, minor = 0, bugfix = 0;
  nlopt_version(&major, &minor, &bugfix);
  return fmt::format("CGAL {}, NLopt {}.{}.{}", CGAL_VERSION_STR, major, minor, bugfix);
}

}  // namespace relsafe::verify
