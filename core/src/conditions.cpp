#include "relsafe/core/conditions.hpp"

#include <array>
#include <utility>

namespace relsafe {
namespace {
constexpr std::array<std::pair<Family, std::string_view>, 8> kFamilyNames{{
    {Family::none, "none"},
    {Family::centralized, "centralized"},
    {Family::cor1, "cor1"},
    {Family::prop1, "prop1"},
    {Family::prop2, "prop2"},
    {Family::thm5, "thm5"},
    {Family::thm6, "thm6"},
    {Family::thm5_decay, "thm5_decay"},
}};
}  // namespace

std::string_view family_name(Family f) {
  for (const auto& [fam, name] : kFamilyNames)
    if (fam == f) return name;
  return "unknown";
}

std::optional<Family> family_from_name(std::string_view name) {
  for (const auto& [fam, n] : kFamilyNames)
    if (n == name) return fam;
  return std::nullopt;
}

std::string family_list() {
  std::string out;
  for (const auto& [fam, name] : kFamilyNames) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

}  // namespace relsafe
