#pragma once
/// @file robot_workers.hpp
/// The threads inside one simulated run (docs/swarm.md, "The N-robot simulator"): each thread owns a
/// contiguous block of the robots, the same in every phase of a step and, but for the robots at the cuts,
/// from step to step (assign(): cut by each robot's work); it runs its block from the front and then takes
/// the robots still left at the backs of the other blocks, one at a time. A robot's state so stays in one
/// core's cache, and as a robot's work in a phase writes only its own state, who runs it changes no bit.
///
/// Contract (tests/sim/robot_workers_test.cpp):
///  - for_each(f) calls f(i) exactly once for every i in 0..n−1, and every call has returned when it
///    returns; f's effects are visible to the caller then.
///  - An exception thrown by f (on any thread) is rethrown by for_each once every call has returned: the
///    one of the lowest robot index among those that threw. On one thread that is the first throw, which
///    ends the phase; on more, the robots after a throw still run, and the workers go on to the next phase.
///  - reset(n) starts over with n robots and one block per thread, threads kept.
///  - RobotWorkers::Lease hands a run the workers its thread used for its last run of the same thread
///    count (or new ones) and takes them back at its end, so that a campaign's or a benchmark's runs do not
///    each start a thread and fill a new malloc arena. Leases nest (a run inside a sink's callback gets
///    workers of its own), and a process made by fork() starts new ones: the child has no copy of the threads.
#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <thread>
#include <type_traits>
#include <vector>

namespace relsafe {

class RobotWorkers {
 public:
  /// Below this many robots a run starts no worker: its phases (tens of µs at 20 robots) are too short to
  /// pay for the hand-over.
  static constexpr int kMinParallelRobots = 32;
  /// The most robots the blocks' words can count; beyond it one thread runs them all.
  static constexpr int kMaxCount = (1 << 20) - 1;

  /// `threads` threads (the calling one included) over robots 0..n−1, one if threads ≤ 1 or n > kMaxCount.
  RobotWorkers(int threads, int n);
  ~RobotWorkers();
  RobotWorkers(const RobotWorkers&) = delete;
  RobotWorkers& operator=(const RobotWorkers&) = delete;

  /// The threads that run the robots, the calling one included.
  int threads_count() const { return static_cast<int>(slots_.size()); }
  /// The worker threads this process has started so far (a Lease's reuse starts none).
  static std::uint64_t threads_started();
  /// Starts over with robots 0..n−1 (0 ≤ n ≤ kMaxCount when threads_count() > 1), one equal block each.
  void reset(int n);

  /// Cuts the robots into one block per thread, each of about the same total weight(i) ≥ 0.
  template <class W>
  void assign(W&& weight) {
    if (pool_.empty()) return;
    std::int64_t total = 0;
    for (int i = 0; i < n_; ++i) total += weight(i);
    std::int64_t sum = 0;
    int t = 1;
    for (int i = 0; i < n_ && t < threads_count(); ++i) {
      for (; t < threads_count() && sum * threads_count() >= total * t; ++t)
        slots_[static_cast<std::size_t>(t)].begin = i;
      sum += weight(i);
    }
    for (; t < threads_count(); ++t) slots_[static_cast<std::size_t>(t)].begin = n_;  // nothing left: empty blocks
  }

  /// f(i) for i = 0..n−1; every call returns before this does.
  template <class F>
  void for_each(F&& f) {
    if (pool_.empty()) {
      for (int i = 0; i < n_; ++i) f(i);
      return;
    }
    using Fn = std::remove_reference_t<F>;
    publish([](void* fn, int i) { (*static_cast<Fn*>(fn))(i); }, const_cast<void*>(static_cast<const void*>(&f)));
    run(0);
    finish_phase();
  }

  /// The workers of one run, kept by the calling thread from one run to the next (see the file's contract).
  class Lease {
   public:
    Lease(int threads, int n);
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    RobotWorkers& operator*() const { return *workers_; }
    RobotWorkers* operator->() const { return workers_.get(); }

   private:
    std::unique_ptr<RobotWorkers> workers_;
  };

 private:
  // A block's word: the phase's number (24 bits), the block's end and its next robot (20 bits each), so that
  // a thread still busy with an earlier phase can claim nothing of this one.
  static constexpr std::uint64_t kPhaseMask = (std::uint64_t{1} << 24) - 1, kField = (std::uint64_t{1} << 20) - 1;
  static constexpr int kSpin = 4000;
  struct alignas(64) Slot {  // one cache line per block: its owner's claims do not disturb the others'
    std::atomic<std::uint64_t> range{0};
    int begin = 0;             ///< the block's first robot (written by assign() between phases)
    std::exception_ptr error;  ///< the first exception its thread caught in this phase (owner only)
    int error_robot = 0;       ///< and the robot it was thrown for
  };
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  /// One robot of a block's word `range`: its next for its owner, its last for the others (false: none left
  /// in this phase).
  static bool claim(std::atomic<std::uint64_t>& range, bool front, int& i);
  int block_end(int t) const { return t + 1 < threads_count() ? slots_[static_cast<std::size_t>(t) + 1].begin : n_; }
  /// Writes the phase's job and blocks, then wakes the workers.
  void publish(void (*job)(void*, int), void* fn);
  /// Thread t's share of the phase: its block, then what is left of the others'.
  void run(int t);
  /// The calling thread waits for the robots the workers took (a short spin, then it blocks) and rethrows
  /// the phase's first exception.
  void finish_phase();
  void work(int t);

  int n_ = 0;
  std::vector<Slot> slots_;  ///< one block per thread, the calling thread's first
  std::vector<std::thread> pool_;
  void (*job_)(void*, int) = nullptr;  ///< written before the phase is published, read after a claim
  void* fn_ = nullptr;
  std::uint64_t phase_ = 0;
  alignas(64) std::atomic<std::uint64_t> generation_{0};
  alignas(64) std::atomic<int> done_{0};
  std::atomic<bool> stop_{false};
  int owner_pid_ = 0;  ///< the process that started the threads (a fork()'s child has none of them)
  friend class Lease;
};

}  // namespace relsafe
