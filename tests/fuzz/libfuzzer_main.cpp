// libFuzzer entry point of one target (RELSAFE_FUZZ=ON builds one executable per target, with
// -DRELSAFE_FUZZ_TARGET=<name of a function of fuzz_targets.hpp>; docs/security.md says how to run them).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return relsafe::fuzz::RELSAFE_FUZZ_TARGET(data, size);
}
