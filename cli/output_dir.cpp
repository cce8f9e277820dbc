#include "output_dir.hpp"

#include <unistd.h>

#include <fstream>
#include <stdexcept>

#include "relsafe/sim/input_error.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {

StagedOutputDir::StagedOutputDir(fs::path target, std::string marker)
    : target_(std::move(target)), marker_(std::move(marker)) {
  if (target_.empty()) throw InputError("--out", "", "expected a directory name");
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    if (!fs::is_directory(target_))
      throw InputError("--out", "", "expected a directory, but '" + target_.string() + "' is a file");
    if (!fs::is_empty(target_) && !fs::exists(target_ / marker_))
      throw InputError("--out", "",
                       "expected a new or empty directory, or an earlier relsafe output (with " + marker_ +
                           "); '" + target_.string() + "' holds other files and is left untouched");
  }
  const fs::path abs = fs::absolute(target_).lexically_normal();
  const fs::path parent = abs.has_filename() ? abs.parent_path() : abs.parent_path().parent_path();
  fs::create_directories(parent);
  const std::string leaf = abs.has_filename() ? abs.filename().string() : abs.parent_path().filename().string();
  staging_ = parent / ("." + leaf + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(staging_);
  fs::create_directories(staging_);
}

StagedOutputDir::~StagedOutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedOutputDir::commit() {
  std::error_code ec;
  const fs::path old = staging_.string() + ".old";
  if (fs::exists(target_)) {
    fs::rename(target_, old);
  }
  fs::rename(staging_, target_);
  fs::remove_all(old, ec);
  committed_ = true;
}

void write_file_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

}  // namespace relsafe::cli
