// robot_workers.hpp: every robot runs once per phase whatever the threads and the blocks' weights; an
// exception reaches the caller (the lowest robot's) after every robot has run, and the workers go on;
// a Lease reuses its thread's workers from run to run, nests, and starts over in a fork()'s child.
#include "relsafe/sim/robot_workers.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <stdexcept>
#include <string>
#include <vector>

namespace {
using namespace relsafe;

/// The number of calls of f(i) for every i of one for_each (each i is written by the one thread that ran it).
std::vector<int> calls_per_robot(RobotWorkers& w, int n) {
  std::vector<int> calls(static_cast<std::size_t>(n), 0);
  w.for_each([&](int i) { ++calls[static_cast<std::size_t>(i)]; });
  return calls;
}

RC_GTEST_PROP(RobotWorkers, EveryRobotRunsOncePerPhase, ()) {
  const int threads = *rc::gen::inRange(1, 5);
  const int n = *rc::gen::inRange(0, 300);
  const auto weights = *rc::gen::container<std::vector<int>>(static_cast<std::size_t>(n), rc::gen::inRange(0, 50));
  RobotWorkers w(threads, n);
  RC_ASSERT(w.threads_count() == std::max(threads, 1));
  for (int phase = 0; phase < 3; ++phase) {
    w.assign([&](int i) { return static_cast<std::int64_t>(weights[static_cast<std::size_t>(i)]) * phase; });
    RC_ASSERT(calls_per_robot(w, n) == std::vector<int>(static_cast<std::size_t>(n), 1));
  }
  const int m = *rc::gen::inRange(0, 300);  // another run's robots on the same threads
  w.reset(m);
  RC_ASSERT(calls_per_robot(w, m) == std::vector<int>(static_cast<std::size_t>(m), 1));
}

TEST(RobotWorkers, TheLowestRobotsExceptionReachesTheCallerAfterEveryRobotRan) {
  constexpr int n = 200;
  for (const int threads : {1, 2, 3}) {
    RobotWorkers w(threads, n);
    std::vector<int> calls(n, 0);
    try {
      w.for_each([&](int i) {
        ++calls[static_cast<std::size_t>(i)];
        if (i == 170 || i == 40 || i == 41) throw std::runtime_error("robot " + std::to_string(i));
      });
      ADD_FAILURE() << "no exception, threads " << threads;
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "robot 40") << "threads " << threads;
    }
    std::vector<int> expected(n, 1);  // one thread stops at the first throw, more run every robot
    if (threads == 1) std::fill(expected.begin() + 41, expected.end(), 0);
    EXPECT_EQ(calls, expected) << "threads " << threads;
    EXPECT_EQ(calls_per_robot(w, n), std::vector<int>(n, 1)) << "the next phase, threads " << threads;
  }
}

TEST(RobotWorkers, ALeaseReusesItsThreadsWorkersAndNests) {
  const int n = RobotWorkers::kMinParallelRobots;
  { RobotWorkers::Lease warm(2, n); }  // this thread now keeps a pool of two
  const std::uint64_t before = RobotWorkers::threads_started();
  for (int run = 0; run < 3; ++run) {
    RobotWorkers::Lease lease(2, n + run);
    EXPECT_EQ(lease->threads_count(), 2);
    EXPECT_EQ(calls_per_robot(*lease, n + run), std::vector<int>(static_cast<std::size_t>(n + run), 1));
  }
  EXPECT_EQ(RobotWorkers::threads_started(), before) << "a run of the same thread count started a thread";
  {
    RobotWorkers::Lease outer(2, n);
    RobotWorkers::Lease inner(2, 2 * n);  // a run inside the outer one's sink: workers of its own
    EXPECT_NE(&*outer, &*inner);
    EXPECT_EQ(RobotWorkers::threads_started(), before + 1);
    EXPECT_EQ(calls_per_robot(*inner, 2 * n), std::vector<int>(2 * n, 1));
    EXPECT_EQ(calls_per_robot(*outer, n), std::vector<int>(n, 1));
  }
  RobotWorkers::Lease small(2, n - 1);  // too few robots for a worker
  EXPECT_EQ(small->threads_count(), 1);
  RobotWorkers::Lease three(3, n);
  EXPECT_EQ(three->threads_count(), 3);
}

TEST(RobotWorkers, AForksChildStartsWorkersOfItsOwn) {
  const int n = 100;
  { RobotWorkers::Lease lease(2, n); }  // the parent keeps a pool whose thread the child will not have
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::alarm(20);  // a child waiting for its parent's thread would hang: the alarm fails it instead
    RobotWorkers::Lease lease(2, n);
    std::atomic<int> calls{0};
    lease->for_each([&](int) { calls.fetch_add(1, std::memory_order_relaxed); });
    ::_exit(calls.load() == n ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "the child was killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
