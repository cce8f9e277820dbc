#pragma once
// SIGINT / SIGTERM: an interrupted command leaves no half-written output behind. While a staging
// directory or a temporary file is being written it is registered here; on a signal the handler kills
// a running gnuplot, removes every registered path and exits with 128 + the signal number
// (130 for SIGINT, 143 for SIGTERM). See interrupt.cpp for why this is safe inside a signal handler.
#include <sys/types.h>

#include <csignal>
#include <filesystem>

namespace relsafe::cli {

/// Installs the handlers. Call once, first thing in main(), on the main thread. A signal that was
/// ignored when relsafe started (e.g. SIGINT of a job run with `&` by a non-interactive shell) stays ignored.
void install_interrupt_handlers();

/// While this object lives, `path` (a file or a directory tree) is removed if the process is interrupted.
class RemoveOnInterrupt {
 public:
  RemoveOnInterrupt() = default;
  explicit RemoveOnInterrupt(const std::filesystem::path& path) { watch(path); }
  ~RemoveOnInterrupt() { release(); }
  RemoveOnInterrupt(const RemoveOnInterrupt&) = delete;
  RemoveOnInterrupt& operator=(const RemoveOnInterrupt&) = delete;
  /// Starts watching `path` (call before creating it; watches one path at a time).
  void watch(const std::filesystem::path& path);
  /// Stops watching the path (it was committed or removed).
  void release();

 private:
  int slot_ = -1;
};

/// While this object lives, the child process `pid` is killed (SIGKILL) if relsafe is interrupted.
class KillOnInterrupt {
 public:
  explicit KillOnInterrupt(pid_t pid);
  ~KillOnInterrupt();
  KillOnInterrupt(const KillOnInterrupt&) = delete;
  KillOnInterrupt& operator=(const KillOnInterrupt&) = delete;
};

/// Holds SIGINT and SIGTERM back in the calling thread for its lifetime (a signal that arrives
/// meanwhile is handled when this object is destroyed): for steps that must not be split, like the
/// two renames that put an output directory in place.
class DeferInterrupts {
 public:
  DeferInterrupts();
  ~DeferInterrupts();
  DeferInterrupts(const DeferInterrupts&) = delete;
  DeferInterrupts& operator=(const DeferInterrupts&) = delete;

 private:
  sigset_t previous_;
};

}  // namespace relsafe::cli
