#pragma once
/// @file input_error.hpp
/// The one exception type for bad user input (parameter sets, scenarios, overrides): it names the
/// file, the key and what was expected. Tools map it to exit code 2.
#include <stdexcept>
#include <string>

namespace relsafe {

class InputError : public std::runtime_error {
 public:
  InputError(std::string source, std::string key, std::string expected)
      : std::runtime_error(compose(source, key, expected)), source_(std::move(source)), key_(std::move(key)),
        expected_(std::move(expected)) {}
  const std::string& source() const { return source_; }
  const std::string& key() const { return key_; }
  const std::string& expected() const { return expected_; }

 private:
  static std::string compose(const std::string& s, const std::string& k, const std::string& e) {
    return k.empty() ? s + ": " + e : s + ": key '" + k + "': " + e;
  }
  std::string source_, key_, expected_;
};

}  // namespace relsafe
