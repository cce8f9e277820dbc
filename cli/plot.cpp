#include "plot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <optional>
#include <thread>

#include "interrupt.hpp"
#include "output_dir.hpp"

extern char** environ;

namespace relsafe::cli {
namespace {

constexpr auto kGnuplotTimeout = std::chrono::seconds(120);

/// The first executable `name` in an absolute directory of PATH (relative entries, which would be
/// resolved in the figure directory, are skipped).
std::optional<std::string> find_in_path(const std::string& name) {
  const char* env = std::getenv("PATH");
  const std::string path = env ? env : "/usr/local/bin:/usr/bin:/bin";
  for (std::size_t begin = 0; begin <= path.size();) {
    const std::size_t end = std::min(path.find(':', begin), path.size());
    const std::string dir = path.substr(begin, end - begin);
    begin = end + 1;
    if (dir.empty() || dir.front() != '/') continue;
    const std::string candidate = dir + "/" + name;
    std::error_code ec;
    if (std::filesystem::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

/// Runs `exe` on `script` in `dir`: stdin and stdout /dev/null, stderr to `log` (relative to dir).
/// Returns true if it exited with status 0 within the timeout.
bool run_gnuplot(const std::string& exe, const std::filesystem::path& dir, const std::string& script,
                 const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&actions);
  posix_spawnattr_init(&attr);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  sigset_t none, defaults;  // the child starts with no signal blocked and SIGINT/SIGTERM at their defaults
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  const std::string arg = "./" + script;  // relative to dir; "./" so that no name reads as an option
  char* argv[] = {const_cast<char*>("gnuplot"), const_cast<char*>(arg.c_str()), nullptr};
  pid_t pid = 0;
  int spawned = 0;
  std::optional<KillOnInterrupt> kill_on_interrupt;
  {
    DeferInterrupts defer;  // an interrupt between the spawn and its registration would miss the child
    spawned = posix_spawn(&pid, exe.c_str(), &actions, &attr, argv, environ);
    if (spawned == 0) kill_on_interrupt.emplace(pid);
  }
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (spawned != 0) return false;

  const auto deadline = std::chrono::steady_clock::now() + kGnuplotTimeout;
  auto pause = std::chrono::milliseconds(1);
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) return false;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return false;
    }
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::milliseconds(50));
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

/// `s` with control characters replaced by spaces (for a script's comment line).
std::string one_line(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  return out;
}

}  // namespace

bool gnuplot_available() { return find_in_path("gnuplot").has_value(); }

std::string gp_quote(std::string_view s) {
  std::string out = "'";
  for (char c : one_line(s)) {
    if (c == '\'') out += '\'';
    out += c;
  }
  return out + "'";
}

bool render_gnuplot(const std::filesystem::path& dir, const std::string& name, const std::string& body, int width,
                    int height) {
  const std::string script = fmt::format(
      "# Regenerate with: gnuplot {0}.gp\n"
      "set terminal pngcairo size {1},{2} enhanced font 'DejaVu Sans,11'\n"
      "set output {3}\n"
      "set datafile separator ','\n"
      "set grid\n{4}\n",
      one_line(name), width, height, gp_quote(name + ".png"), body);
  write_file_atomic(dir / (name + ".gp"), script);
  const auto exe = find_in_path("gnuplot");
  if (!exe) return false;
  const std::string log = name + ".gp.log";
  const bool ok = run_gnuplot(*exe, dir, name + ".gp", log) && std::filesystem::exists(dir / (name + ".png"));
  std::error_code ec;
  if (ok) std::filesystem::remove(dir / log, ec);
  return ok;
}

}  // namespace relsafe::cli
