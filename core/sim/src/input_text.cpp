#include "relsafe/sim/input_text.hpp"

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <set>
#include <sstream>
#include <vector>

#include "relsafe/sim/input_error.hpp"

namespace relsafe {

std::string read_input_file(const std::string& path, std::string_view what, std::size_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, "", fmt::format("cannot open the {} for reading", what));
  if (fs::is_directory(st))
    throw InputError(path, "", fmt::format("expected a {} (a regular file), got a directory", what));
  if (!fs::is_regular_file(st))
    throw InputError(path, "", fmt::format("expected a {} (a regular file), got a device, pipe or socket", what));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", fmt::format("cannot open the {} for reading", what));
  std::string text;
  char buf[1 << 16];
  while (text.size() <= max_bytes && in) {
    const std::size_t want = std::min(sizeof buf, max_bytes + 1 - text.size());
    in.read(buf, static_cast<std::streamsize>(want));
    text.append(buf, static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw InputError(path, "", fmt::format("could not read the {} (an I/O error)", what));
  if (text.size() > max_bytes)
    throw InputError(path, "", fmt::format("expected a {} of at most {} bytes, got a larger file", what, max_bytes));
  require_utf8(text, path);
  return text;
}

namespace {

/// Length of the well-formed UTF-8 sequence starting at s[i] (Unicode 15, table 3-7), 0 if ill-formed.
std::size_t utf8_sequence_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return i + k < s.size() ? static_cast<unsigned char>(s[i + k]) : 0u; };
  const unsigned b0 = byte(0);
  if (b0 < 0x80) return 1;
  auto cont = [&](std::size_t k, unsigned lo = 0x80, unsigned hi = 0xBF) { return byte(k) >= lo && byte(k) <= hi; };
  if (b0 >= 0xC2 && b0 <= 0xDF) return cont(1) ? 2 : 0;
  if (b0 == 0xE0) return cont(1, 0xA0) && cont(2) ? 3 : 0;        // no overlong forms
  if (b0 == 0xED) return cont(1, 0x80, 0x9F) && cont(2) ? 3 : 0;  // no surrogates
  if (b0 >= 0xE1 && b0 <= 0xEF) return cont(1) && cont(2) ? 3 : 0;
  if (b0 == 0xF0) return cont(1, 0x90) && cont(2) && cont(3) ? 4 : 0;
  if (b0 >= 0xF1 && b0 <= 0xF3) return cont(1) && cont(2) && cont(3) ? 4 : 0;
  if (b0 == 0xF4) return cont(1, 0x80, 0x8F) && cont(2) && cont(3) ? 4 : 0;  // at most U+10FFFF
  return 0;
}

/// Walks the parser's events (no node tree, so an alias costs one event however much it would expand)
/// and refuses a second document, a key that is not a scalar, and a key used twice in one mapping.
class StrictYamlChecker : public YAML::EventHandler {
 public:
  explicit StrictYamlChecker(const std::string& source) : source_(source) {}

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1)
      throw InputError(source_, "",
                       fmt::format("expected one YAML document, got a second one at line {}", mark.line + 1));
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { scalar(mark, "~"); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    if (expecting_key()) not_a_scalar_key(mark, "an alias");
    value_done();
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string& value) override {
    scalar(mark, value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(mark, false);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(mark, true);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    bool map = false;
    std::string path;  ///< dotted path of this container
    std::set<std::string> keys;
    bool expecting_key = true;  ///< maps: the next node is a key
    std::string key;            ///< maps: the key of the value being read
    std::size_t index = 0;      ///< sequences: the index of the next item
  };

  bool expecting_key() const { return !stack_.empty() && stack_.back().map && stack_.back().expecting_key; }

  std::string child_path() const {
    if (stack_.empty()) return "";
    const Frame& f = stack_.back();
    if (f.map) return f.path.empty() ? f.key : f.path + "." + f.key;
    return f.path + "[" + std::to_string(f.index) + "]";
  }

  [[noreturn]] void not_a_scalar_key(const YAML::Mark& mark, const char* got) const {
    throw InputError(source_, stack_.back().path,
                     fmt::format("expected plain scalar keys, got {} as a key at line {}", got, mark.line + 1));
  }

  void scalar(const YAML::Mark& mark, const std::string& value) {
    if (expecting_key()) {
      Frame& f = stack_.back();
      if (!f.keys.insert(value).second)
        throw InputError(
            source_, f.path.empty() ? value : f.path + "." + value,
            fmt::format("expected each key once in its mapping, got '{}' again at line {}", value, mark.line + 1));
      f.key = value;
      f.expecting_key = false;
      return;
    }
    value_done();
  }

  void open(const YAML::Mark& mark, bool map) {
    if (expecting_key()) not_a_scalar_key(mark, map ? "a mapping" : "a list");
    Frame f;
    f.map = map;
    f.path = child_path();
    stack_.push_back(std::move(f));
  }

  void close() {
    stack_.pop_back();
    value_done();
  }

  /// A value (scalar, alias or closed container) is complete in the enclosing container.
  void value_done() {
    if (stack_.empty()) return;
    Frame& f = stack_.back();
    if (f.map) f.expecting_key = true;
    else ++f.index;
  }

  const std::string& source_;
  int documents_ = 0;
  std::vector<Frame> stack_;
};

}  // namespace

void require_utf8(std::string_view text, const std::string& source) {
  std::size_t line = 1, line_start = 0;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8_sequence_length(text, i);
    if (n == 0)
      throw InputError(source, "",
                       fmt::format("expected UTF-8 text, got the byte 0x{:02X} at line {}, column {} (byte offset {})",
                                   static_cast<unsigned char>(text[i]), line, i - line_start + 1, i));
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
    i += n;
  }
}

void require_strict_yaml(const std::string& text, const std::string& source) {
  require_utf8(text, source);
  try {
    std::stringstream in(text);
    YAML::Parser parser(in);
    StrictYamlChecker checker(source);
    while (parser.HandleNextDocument(checker)) {
    }
  } catch (const YAML::ParserException& e) {
    throw InputError(source, "",
                     fmt::format("not valid YAML (line {}, column {}): {}", e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

}  // namespace relsafe
