#pragma once
/// @file input_text.hpp
/// Every text file relsafe reads (parameter sets, scenarios, layout files) comes in through here: a
/// regular file of at most kMaxInputFileBytes, valid UTF-8, and — for YAML — exactly one document
/// whose mappings use each key once. Each refusal is an InputError naming the file and what was
/// expected (docs/security.md, "Inputs and limits").
#include <cstddef>
#include <string>
#include <string_view>

namespace relsafe {

/// Largest input file read (16 MiB): the bundled examples are a few kB.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{16} << 20;

/// The whole content of `path`, checked: it must name a regular file (not a directory, a device or a
/// pipe) of at most `max_bytes` bytes (at most max_bytes + 1 are ever read) holding valid UTF-8.
/// `what` says what the file should be ("parameter set", "layout file") in messages.
std::string read_input_file(const std::string& path, std::string_view what, std::size_t max_bytes = kMaxInputFileBytes);

/// Throws InputError(source, "", ...) with the line and column of the first byte that is not part of
/// a well-formed UTF-8 sequence (overlong forms, surrogates and code points above U+10FFFF refused).
void require_utf8(std::string_view text, const std::string& source);

/// Checks YAML text without building a node tree (so aliases are not expanded): valid UTF-8, valid
/// YAML, at most one document, every mapping key a scalar used once in its mapping. Throws
/// InputError naming `source`, the dotted key path and the line.
void require_strict_yaml(const std::string& text, const std::string& source);

}  // namespace relsafe
