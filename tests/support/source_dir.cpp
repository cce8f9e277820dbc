// The one file compiled with the source tree's path (RELSAFE_SOURCE_DIR), so that test and benchmark files
// compile to the same objects in every checkout.
#include "relsafe/testing/source_dir.hpp"

std::string relsafe::testing::source_dir() { return RELSAFE_SOURCE_DIR; }
