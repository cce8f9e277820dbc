#pragma once
// A file written row by row as results stream in (per-run time series, replay rows): buffered, under
// a temporary name, renamed into place by close(). Nothing is kept in memory beyond the buffer.
#include <filesystem>
#include <fstream>
#include <string_view>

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

}  // namespace relsafe::cli
