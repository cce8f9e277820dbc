#include "output_dir.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <fmt/format.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "relsafe/sim/input_error.hpp"
#include "relsafe/version.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

// Names relsafe derives from an output name: `.NAME.partial-PID.old` (staging) and `.NAME.tmp-PID-N`
// (temporary file) must fit NAME_MAX (255 on Linux file systems), so a name leaves room for them.
constexpr std::size_t kNameMax = 255;
constexpr std::size_t kSuffixRoom = 32;

std::atomic<unsigned> g_temp_counter{0};

/// `s` for a message: control characters shown as '?'.
std::string shown(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return "'" + out + "'";
}

/// Refuses an empty path, control characters in it, and a last component too long to stage.
void check_path_text(const std::string& option, const fs::path& path) {
  const std::string s = path.string();
  if (s.empty()) throw InputError(option, "", "expected a path, got an empty string");
  for (char c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      throw InputError(option, "", "expected a path without control characters (newline, tab, ...), got " + shown(s));
  const std::string leaf = fs::path(s).lexically_normal().filename().string();
  if (leaf.size() + kSuffixRoom > kNameMax)
    throw InputError(option, "",
                     fmt::format("expected a last path component of at most {} characters, got {}",
                                 kNameMax - kSuffixRoom, leaf.size()));
}

fs::path absolute_normal(const std::string& option, const fs::path& p) {
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec);
  if (ec) throw InputError(option, "", "cannot resolve " + shown(p.string()) + " (" + ec.message() + ")");
  abs = abs.lexically_normal();
  return abs.has_filename() ? abs : abs.parent_path();
}

/// The nearest ancestor of `dir` (or `dir` itself) that exists; it must be a directory.
fs::path existing_directory_above(const std::string& option, const fs::path& dir) {
  fs::path p = dir;
  std::error_code ec;
  while (!fs::exists(fs::status(p, ec)) && p.has_relative_path()) p = p.parent_path();
  if (!fs::is_directory(fs::status(p, ec)))
    throw InputError(option, "",
                     "expected a path inside a directory, but " + shown(p.string()) + " is not a directory");
  return p;
}

/// The name of the temporary file of `path` in directory `dir`, unique within the process.
fs::path temp_file_name(const fs::path& dir, const fs::path& path) {
  return dir / fmt::format(".{}.tmp-{}-{}", path.filename().string(), ::getpid(), g_temp_counter++);
}

/// Refuses unless a file can be created in `dir`: creates and removes the temporary file of `path`.
void probe_writable(const std::string& option, const fs::path& dir, const fs::path& path) {
  const fs::path probe = temp_file_name(dir, path);
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0)
    throw InputError(option, "", "cannot write into " + shown(dir.string()) + " (" + std::strerror(errno) + ")");
  ::close(fd);
  ::unlink(probe.c_str());
}

bool has_marker(const fs::path& dir) {
  std::error_code ec;
  const fs::path marker = dir / kOutputMarker;
  if (!fs::is_regular_file(fs::symlink_status(marker, ec))) return false;
  std::ifstream in(marker);
  std::string first;
  return static_cast<bool>(std::getline(in, first)) && first == kOutputMarkerLine;
}

/// `.LEAF.partial-PID` and `.LEAF.partial-PID.old` beside `leaf` whose process no longer exists.
void remove_stale_staging(const fs::path& parent, const std::string& leaf) {
  const std::string prefix = "." + leaf + ".partial-";
  std::vector<fs::path> stale;
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    std::string_view rest = std::string_view(name).substr(prefix.size());
    if (rest.ends_with(".old")) rest.remove_suffix(4);
    pid_t pid = 0;
    const auto [end_of_number, err] = std::from_chars(rest.data(), rest.data() + rest.size(), pid);
    if (err != std::errc() || end_of_number != rest.data() + rest.size() || pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // a live process's (or one we may not signal)
    stale.push_back(it->path());
  }
  for (const auto& p : stale) fs::remove_all(p, ec);
}

}  // namespace

std::string output_dir_help(const std::string& what) {
  return what + "; a new or empty directory, or an earlier relsafe output (marked by its " +
         std::string(kOutputMarker) + " file), replaced atomically; any other existing directory is refused";
}

void check_output_file(const std::string& option, const fs::path& path) {
  check_path_text(option, path);
  if (!path.has_filename())
    throw InputError(option, "", "expected a file name, got the directory " + shown(path.string()));
  const fs::path abs = absolute_normal(option, path);
  std::error_code ec;
  const fs::file_status st = fs::status(abs, ec);
  if (fs::is_directory(st))
    throw InputError(option, "", "expected a file, but " + shown(path.string()) + " is a directory");
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw InputError(option, "", "expected a regular file, but " + shown(path.string()) + " is not one");
  probe_writable(option, existing_directory_above(option, abs.parent_path()), abs);
}

StagedOutputDir::StagedOutputDir(fs::path target, const std::string& option, std::string command)
    : target_(std::move(target)), command_(std::move(command)) {
  check_path_text(option, target_);
  const fs::path abs = absolute_normal(option, target_);
  if (abs == abs.root_path()) throw InputError(option, "", "expected a directory other than the file-system root");
  std::error_code ec;
  const fs::file_status st = fs::status(abs, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st))
      throw InputError(option, "", "expected a directory, but " + shown(target_.string()) + " is a file");
    const bool empty = fs::is_empty(abs, ec);
    if (ec)
      throw InputError(option, "", "cannot read the directory " + shown(target_.string()) + " (" + ec.message() + ")");
    if (!empty && !has_marker(abs))
      throw InputError(option, "",
                       fmt::format("expected a new or empty directory, or an earlier relsafe output (marked by {}); {} "
                                   "holds other files and is left untouched",
                                   kOutputMarker, shown(target_.string())));
  } else if (fs::is_symlink(fs::symlink_status(abs, ec))) {
    throw InputError(option, "",
                     "expected a directory, but " + shown(target_.string()) + " is a dangling symbolic link");
  }
  const fs::path parent = abs.parent_path();
  existing_directory_above(option, parent);
  fs::create_directories(parent, ec);
  if (ec)
    throw InputError(option, "", "cannot create the directory " + shown(parent.string()) + " (" + ec.message() + ")");
  const std::string leaf = abs.filename().string();
  remove_stale_staging(parent, leaf);
  staging_ = parent / ("." + leaf + ".partial-" + std::to_string(::getpid()));
  watch_.watch(staging_);
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec)
    throw InputError(option, "", "cannot write into " + shown(parent.string()) + " (" + ec.message() + ")");
}

StagedOutputDir::~StagedOutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedOutputDir::commit() {
  write_file_atomic(staging_ / kOutputMarker,
                    fmt::format("{}\ncommand: {}\nversion: {}\n", kOutputMarkerLine, command_, kVersion));
  const fs::path old = staging_.string() + ".old";
  RemoveOnInterrupt old_watch;
  {
    DeferInterrupts defer;  // never stop between the two renames
    std::error_code ec;
    const bool replace = fs::exists(fs::symlink_status(target_, ec));
    if (replace) {
      old_watch.watch(old);
      fs::rename(target_, old, ec);
      if (ec) throw std::runtime_error("cannot replace " + target_.string() + ": " + ec.message());
    }
    fs::rename(staging_, target_, ec);
    if (ec) {
      std::error_code back;
      if (replace) fs::rename(old, target_, back);
      throw std::runtime_error("cannot write " + target_.string() + ": " + ec.message());
    }
    committed_ = true;
    watch_.release();
  }
  std::error_code ec;
  fs::remove_all(old, ec);
}

void write_file_atomic(const fs::path& path, const std::string& text) {
  const fs::path parent = path.parent_path();
  std::error_code ec;
  if (!parent.empty()) fs::create_directories(parent, ec);  // a failure shows when the file is opened
  const fs::path tmp = temp_file_name(parent, path);
  RemoveOnInterrupt watch(tmp);
  const auto fail = [&](const std::string& why) {
    std::error_code rm;
    fs::remove(tmp, rm);
    throw std::runtime_error("cannot write " + path.string() + (why.empty() ? "" : ": " + why));
  };
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) fail(std::strerror(errno));
    out << text;
    if (!out.flush()) fail("");
  }
  fs::rename(tmp, path, ec);
  if (ec) fail(ec.message());
}

}  // namespace relsafe::cli
