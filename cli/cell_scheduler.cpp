#include "cell_scheduler.hpp"

#include <fmt/format.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

namespace relsafe::cli {
namespace {

class LocalScheduler final : public CellScheduler {
 public:
  bool coordinator() const override { return true; }
  std::string describe(int threads) const override {
    return fmt::format("1 process, {} thread{}", threads, threads == 1 ? "" : "s");
  }
  bool go_ahead(bool ok) override { return ok; }
  void run(const std::vector<long long>& pending, int threads, const std::string&, const EvaluateCell& evaluate,
           const StoreCell& store) override {
    std::size_t k = 0;
    run_local_cells(
        threads,
        [&]() -> std::optional<long long> {
          if (k == pending.size()) return std::nullopt;
          return pending[k++];
        },
        evaluate, store);
  }
};

}  // namespace

std::unique_ptr<CellScheduler> make_local_scheduler() { return std::make_unique<LocalScheduler>(); }

void run_local_cells(int threads, const std::function<std::optional<long long>()>& next, const EvaluateCell& evaluate,
                     const StoreCell& store, const std::function<bool()>& poll) {
  std::mutex m;
  std::condition_variable cv;
  std::deque<std::pair<long long, std::string>> done;
  std::exception_ptr error;
  int running = threads;
  bool stop = false;
  const auto take = [&]() -> std::optional<long long> {
    std::lock_guard lock(m);
    if (stop) return std::nullopt;
    return next();
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      try {
        while (const auto index = take()) {
          std::string record = evaluate(*index);
          std::lock_guard lock(m);
          done.emplace_back(*index, std::move(record));
          cv.notify_one();
        }
      } catch (...) {
        std::lock_guard lock(m);
        if (!error) error = std::current_exception();
        stop = true;
      }
      std::lock_guard lock(m);
      --running;
      cv.notify_one();
    });
  bool serving = static_cast<bool>(poll);
  const auto join = [&] {
    for (auto& t : pool) t.join();
  };
  try {
    for (;;) {
      std::unique_lock lock(m);
      if (serving) {
        cv.wait_for(lock, std::chrono::milliseconds(1), [&] { return !done.empty() || running == 0; });
      } else {
        cv.wait(lock, [&] { return !done.empty() || running == 0; });
      }
      while (!done.empty()) {
        auto [index, record] = std::move(done.front());
        done.pop_front();
        lock.unlock();
        store(index, record);
        lock.lock();
      }
      if (error) break;
      const bool idle = running == 0;
      lock.unlock();
      if (serving) serving = poll();  // may take indices through `next` (under the same lock, in take-order)
      if (idle && !serving) break;
    }
  } catch (...) {
    {
      std::lock_guard lock(m);
      stop = true;
    }
    join();
    throw;
  }
  join();
  if (error) std::rethrow_exception(error);
}

int launcher_world_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* v = std::getenv(name)) return std::atoi(v);
  return 0;
}

}  // namespace relsafe::cli
