// Design. The handler runs the cleanup itself, on the main thread, and never returns there:
//  * Only the main thread writes the staging directories and temporary files. A signal that the
//    kernel delivers to another thread (a worker of a campaign) is forwarded to the main thread with
//    pthread_kill and that handler returns; the worker goes on computing, it touches no file.
//  * On the main thread the handler interrupts whatever the main thread was doing, so nothing writes
//    into a registered path while it is removed (a watcher thread could not stop the main thread from
//    re-creating a directory it had just removed).
//  * The handler uses only async-signal-safe calls: kill, openat, getdents64 (a raw system call),
//    unlinkat, close, _exit, pthread_self, pthread_kill, and lock-free atomics on a fixed table of
//    paths (no allocation, no locks, no stdio). A slot is claimed by the handler (ready -> taken)
//    before it reads the path, so a thread releasing it at the same moment cannot change it.
//  * Both signals are blocked while the handler runs (sa_mask), so a second signal cannot re-enter it.
#include "interrupt.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>

namespace relsafe::cli {
namespace {

constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
enum SlotState : int { kFree = 0, kWriting = 1, kReady = 2, kTaken = 3 };

struct Slot {
  std::atomic<int> state{kFree};
  char path[kPathMax];
};

std::array<Slot, kSlots> g_slots;
std::atomic<pid_t> g_child{0};
pthread_t g_main_thread;
std::atomic<bool> g_installed{false};

struct LinuxDirent64 {  // the record layout of getdents64(2)
  ino64_t d_ino;
  off64_t d_off;
  unsigned short d_reclen;
  unsigned char d_type;
  char d_name[1];
};

/// Removes `name` (relative to `dirfd`): a file, or a directory with everything in it.
void remove_tree(int dirfd, const char* name, int depth) {
  if (::unlinkat(dirfd, name, 0) == 0 || errno == ENOENT) return;
  if (depth > 24) return;
  const int fd = ::openat(dirfd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  alignas(8) char buf[4096];
  for (;;) {
    const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
    if (n <= 0) break;
    for (long off = 0; off < n;) {
      const auto* d = reinterpret_cast<const LinuxDirent64*>(buf + off);
      off += d->d_reclen;
      if (std::strcmp(d->d_name, ".") == 0 || std::strcmp(d->d_name, "..") == 0) continue;
      remove_tree(fd, d->d_name, depth + 1);
    }
  }
  ::close(fd);
  ::unlinkat(dirfd, name, AT_REMOVEDIR);
}

extern "C" void on_interrupt(int sig) {
  if (!pthread_equal(pthread_self(), g_main_thread)) {
    pthread_kill(g_main_thread, sig);  // the main thread cleans up (see above)
    return;
  }
  if (const pid_t child = g_child.load(); child > 0) ::kill(child, SIGKILL);
  for (Slot& s : g_slots) {
    int expected = kReady;
    if (s.state.compare_exchange_strong(expected, kTaken)) remove_tree(AT_FDCWD, s.path, 0);
  }
  ::_exit(128 + sig);
}

}  // namespace

void install_interrupt_handlers() {
  g_main_thread = pthread_self();
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sa.sa_flags = SA_RESTART;  // a forwarding worker thread's system calls go on
  for (int sig : {SIGINT, SIGTERM}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &sa, nullptr);
  }
  g_installed = true;
}

void RemoveOnInterrupt::watch(const std::filesystem::path& path) {
  release();
  const std::string p = std::filesystem::absolute(path).string();
  if (!g_installed || p.size() >= kPathMax) return;  // not watched: the next run removes a stale staging dir
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (!g_slots[static_cast<std::size_t>(i)].state.compare_exchange_strong(expected, kWriting)) continue;
    std::memcpy(g_slots[static_cast<std::size_t>(i)].path, p.c_str(), p.size() + 1);
    g_slots[static_cast<std::size_t>(i)].state.store(kReady);
    slot_ = i;
    return;
  }
}

void RemoveOnInterrupt::release() {
  if (slot_ < 0) return;
  int expected = kReady;  // if the handler has taken it, the process is about to exit anyway
  g_slots[static_cast<std::size_t>(slot_)].state.compare_exchange_strong(expected, kFree);
  slot_ = -1;
}

KillOnInterrupt::KillOnInterrupt(pid_t pid) { g_child.store(pid); }
KillOnInterrupt::~KillOnInterrupt() { g_child.store(0); }

DeferInterrupts::DeferInterrupts() {
  sigset_t s;
  sigemptyset(&s);
  sigaddset(&s, SIGINT);
  sigaddset(&s, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &s, &previous_);
}

DeferInterrupts::~DeferInterrupts() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

}  // namespace relsafe::cli
