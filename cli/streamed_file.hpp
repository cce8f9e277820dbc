#pragma once
// A file written row by row as results stream in (per-run time series, replay rows): buffered, under
// a temporary name, renamed into place by close(). Nothing is kept in memory beyond the buffer.
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>

namespace relsafe::cli {

class StreamedFile {
 public:
  explicit StreamedFile(std::filesystem::path path);
  ~StreamedFile();  ///< removes the temporary file unless closed
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;

  void write(std::string_view text) { out_.write(text.data(), static_cast<std::streamsize>(text.size())); }
  /// Flushes and renames the file into place; throws std::runtime_error when it could not be written.
  void close();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_, tmp_;
  std::ofstream out_;
  bool closed_ = false;
};

/// One CSV line built cell by cell: numbers as printf's %.9g (std::to_chars, about twice as fast as
/// fmt for this format; inf and nan as such), or non-finite ones as empty cells (finite_or_empty).
class CsvLine {
 public:
  CsvLine& number(double x) {
    separate();
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 9);
    text_.append(buf, r.ptr);
    return *this;
  }
  CsvLine& finite_or_empty(double x) { return std::isfinite(x) ? number(x) : empty(); }
  CsvLine& integer(long long n) {
    separate();
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, n);
    text_.append(buf, r.ptr);
    return *this;
  }
  CsvLine& empty(int cells = 1) {
    for (int i = 0; i < cells; ++i) separate();
    return *this;
  }
  /// The line with its newline; the builder is empty again.
  std::string take() {
    text_ += '\n';
    first_ = true;
    return std::exchange(text_, {});
  }

 private:
  void separate() {
    if (!first_) text_ += ',';
    first_ = false;
  }
  std::string text_;
  bool first_ = true;
};

}  // namespace relsafe::cli
