#include "relsafe/sim/robot_workers.hpp"

#include <unistd.h>

#include <algorithm>

namespace relsafe {

namespace {

std::atomic<std::uint64_t> worker_threads_started{0};

}  // namespace

bool RobotWorkers::claim(std::atomic<std::uint64_t>& range, bool front, int& i) {
  std::uint64_t cur = range.load(std::memory_order_acquire);
  for (;;) {
    const int b = static_cast<int>(cur & kField), e = static_cast<int>(cur >> 20 & kField);
    if (b >= e) return false;
    const std::uint64_t next = front ? cur + 1 : cur - (std::uint64_t{1} << 20);
    if (range.compare_exchange_weak(cur, next, std::memory_order_acq_rel, std::memory_order_acquire)) {
      i = front ? b : e - 1;
      return true;
    }
  }
}

std::uint64_t RobotWorkers::threads_started() { return worker_threads_started.load(std::memory_order_relaxed); }

RobotWorkers::RobotWorkers(int threads, int n)
    : slots_(static_cast<std::size_t>(n > kMaxCount ? 1 : std::max(threads, 1))),
      owner_pid_(static_cast<int>(::getpid())) {
  reset(n);
  for (int t = 1; t < threads_count(); ++t) {
    pool_.emplace_back([this, t] { work(t); });
    worker_threads_started.fetch_add(1, std::memory_order_relaxed);
  }
}

RobotWorkers::~RobotWorkers() {
  stop_.store(true, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (auto& th : pool_) th.join();
}

void RobotWorkers::reset(int n) {
  n_ = n;
  for (std::size_t t = 0; t < slots_.size(); ++t) slots_[t].begin = static_cast<int>(t) * n / threads_count();
}

void RobotWorkers::publish(void (*job)(void*, int), void* fn) {
  job_ = job;
  fn_ = fn;
  done_.store(0, std::memory_order_relaxed);
  phase_ = (phase_ + 1) & kPhaseMask;
  for (int t = 0; t < threads_count(); ++t) {
    const int b = slots_[static_cast<std::size_t>(t)].begin, e = block_end(t);
    slots_[static_cast<std::size_t>(t)].range.store(
        phase_ << 40 | static_cast<std::uint64_t>(e) << 20 | static_cast<std::uint64_t>(b), std::memory_order_release);
  }
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
}

void RobotWorkers::run(int t) {
  // n_ is read before this thread's last robot is counted: once the caller has seen them all, it may
  // reset() for the next run while this thread is still here.
  const int n = n_;
  Slot& own = slots_[static_cast<std::size_t>(t)];
  int count = 0, i = 0;
  auto one = [&] {
    try {
      job_(fn_, i);
    } catch (...) {  // kept for the caller (finish_phase); the robots after it still run
      if (!own.error || i < own.error_robot) {
        own.error = std::current_exception();
        own.error_robot = i;
      }
    }
    ++count;
  };
  while (claim(own.range, true, i)) one();
  for (int k = 1; k < threads_count(); ++k)
    while (claim(slots_[static_cast<std::size_t>((t + k) % threads_count())].range, false, i)) one();
  if (count > 0 && done_.fetch_add(count, std::memory_order_acq_rel) + count == n) done_.notify_one();
}

void RobotWorkers::finish_phase() {
  int done = 0;
  for (int spin = 0; (done = done_.load(std::memory_order_acquire)) != n_ && spin < kSpin; ++spin) pause();
  while ((done = done_.load(std::memory_order_acquire)) != n_) done_.wait(done, std::memory_order_acquire);
  Slot* first = nullptr;  // every thread's count is in, so their errors are visible here
  for (Slot& s : slots_)
    if (s.error && (!first || s.error_robot < first->error_robot)) first = &s;
  if (!first) return;
  const std::exception_ptr e = first->error;
  for (Slot& s : slots_) s.error = nullptr;
  std::rethrow_exception(e);
}

void RobotWorkers::work(int t) {
  std::uint64_t seen = 0;
  for (;;) {
    std::uint64_t g = 0;
    for (int spin = 0; (g = generation_.load(std::memory_order_acquire)) == seen && spin < kSpin; ++spin) pause();
    while ((g = generation_.load(std::memory_order_acquire)) == seen) generation_.wait(seen, std::memory_order_acquire);
    seen = g;
    if (stop_.load(std::memory_order_relaxed)) return;
    run(t);
  }
}

namespace {

/// The workers this thread's last run of more than one thread gave back, if any.
thread_local std::unique_ptr<RobotWorkers> idle_workers;

}  // namespace

RobotWorkers::Lease::Lease(int threads, int n) {
  const int t = n < kMinParallelRobots || n > kMaxCount ? 1 : std::max(threads, 1);
  if (idle_workers && idle_workers->owner_pid_ != static_cast<int>(::getpid()))
    (void)idle_workers.release();  // a fork()'s child: its parent's threads are not here to join
  if (t > 1 && idle_workers && idle_workers->threads_count() == t) {
    workers_ = std::move(idle_workers);
    workers_->reset(n);
  } else {
    workers_ = std::make_unique<RobotWorkers>(t, n);
  }
}

RobotWorkers::Lease::~Lease() {
  // Kept for the next run (in place of any kept before: a nested run's, or of another thread count).
  if (workers_->threads_count() > 1 && workers_->owner_pid_ == static_cast<int>(::getpid()))
    idle_workers = std::move(workers_);
}

}  // namespace relsafe
