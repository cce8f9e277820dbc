#pragma once
// The source tree's root, for tests and benchmarks that read the bundled examples, docs and corpora.
#include <string>

namespace relsafe::testing {

/// The root of the source tree this build was configured from (no trailing slash).
std::string source_dir();

}  // namespace relsafe::testing
