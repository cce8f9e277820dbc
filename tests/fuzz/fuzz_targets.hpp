#pragma once
// Fuzz targets: each takes arbitrary bytes, hands them to one input reader and returns normally when the
// reader accepted them or refused them the documented way (relsafe::InputError, or CLI11's parse errors for
// the command line). Anything else escaping — another exception, a crash, undefined behaviour — is a
// finding. Run by fuzz_driver_test.cpp (corpus replay plus a seeded mutation loop, label `unit`, so CI runs
// it under ASan + UBSan) and, with -DRELSAFE_FUZZ=ON, by libFuzzer (libfuzzer_main.cpp; docs/security.md).
#include <cstddef>
#include <cstdint>

namespace relsafe::fuzz {

/// parse_parameter_set on the bytes as YAML text.
int parameter_set(const std::uint8_t* data, std::size_t size);
/// parse_scenario on the bytes as scenario text; lines "#! key=value" are also applied as --set overrides.
int scenario(const std::uint8_t* data, std::size_t size);
/// verify::parse_layout_set on the bytes.
int layout(const std::uint8_t* data, std::size_t size);
/// The relsafe command line (every command registered, none run): the bytes are argv, one argument per line.
int cli(const std::uint8_t* data, std::size_t size);

}  // namespace relsafe::fuzz
