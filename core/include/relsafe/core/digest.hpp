#pragma once
/// @file digest.hpp
/// A file's checksum: 64-bit FNV-1a, the one function behind the sweep's spec hash and cell checksums and the
/// proof files' names of their sibling lemmas (certify writes it, the proof checker recomputes it). It detects
/// damage and mix-ups, not tampering: it is not cryptographic.
#include <cstdint>
#include <string>
#include <string_view>

namespace relsafe {

/// 64-bit FNV-1a of `bytes` as 16 lower-case hex digits.
inline std::string fnv1a64_hex(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  std::string hex(16, '0');
  for (int k = 15; k >= 0; --k, h >>= 4) hex[static_cast<std::size_t>(k)] = "0123456789abcdef"[h & 0xF];
  return hex;
}

}  // namespace relsafe
