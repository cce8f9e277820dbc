#pragma once
// Outputs that appear whole or not at all, checked before any work (docs/security.md):
//  * a directory output is written into a staging directory beside the target, which is renamed
//    into place only when complete, and marked as relsafe's with the file `.relsafe-output`;
//  * a file output is written to a hidden temporary file in the same directory and renamed.
#include <filesystem>
#include <string>
#include <string_view>

#include "interrupt.hpp"

namespace relsafe::cli {

/// The marker file of every committed output directory, and its first line.
inline constexpr std::string_view kOutputMarker = ".relsafe-output";
inline constexpr std::string_view kOutputMarkerLine = "relsafe output directory; safe to replace by relsafe";

/// Help text of an output-directory option: `what` it is, then the rule for an existing directory.
std::string output_dir_help(const std::string& what);

/// Throws InputError (naming `option`) unless `path` can be written as a file: not empty, no control
/// characters, not a directory or other non-regular file, its parent a directory (or one that can be
/// created), and files can be created there (probed by creating and removing a temporary file).
void check_output_file(const std::string& option, const std::filesystem::path& path);

class StagedOutputDir {
 public:
  /// Prepares a staging directory for `target` (the value of `option`, written by `command`).
  /// Refuses (InputError) a target that is not a directory, and an existing non-empty directory
  /// that is not marked as an earlier relsafe output; removes stale staging directories of `target`
  /// that belonged to processes which no longer exist.
  StagedOutputDir(std::filesystem::path target, const std::string& option, std::string command);
  ~StagedOutputDir();  ///< removes the staging directory unless committed
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  /// Writes the marker and atomically replaces the target with the staged directory.
  void commit();

 private:
  std::filesystem::path target_, staging_;
  std::string command_;
  RemoveOnInterrupt watch_;
  bool committed_ = false;
};

/// Writes `text` to `path` through a unique hidden temporary file in the same directory
/// (`.NAME.tmp-PID-N`, removed on failure) and a rename; creates missing parent directories.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace relsafe::cli
