#pragma once
// Output directories that appear whole or not at all: everything is written into a staging
// directory beside the target, which is renamed into place only when complete.
#include <filesystem>
#include <string>

namespace relsafe::cli {

class StagedOutputDir {
 public:
  /// Prepares a staging directory for `target`. Refuses (InputError) to replace an existing
  /// non-empty directory that is not a previous relsafe output (marker file `marker`).
  StagedOutputDir(std::filesystem::path target, std::string marker);
  ~StagedOutputDir();  ///< removes the staging directory unless committed
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  /// Atomically replaces the target with the staged directory.
  void commit();

 private:
  std::filesystem::path target_, staging_;
  std::string marker_;
  bool committed_ = false;
};

/// Writes `text` to `path` through a temporary file and a rename.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace relsafe::cli
