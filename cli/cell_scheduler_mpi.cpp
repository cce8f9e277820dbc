// The scheduler of a build with MPI (selected by CMake). Under mpirun, rank 0 is the coordinator: its
// main thread serves the other ranks — each asks for the next cell index, computes it and sends the
// record back with its next request — while its own threads compute cells too; rank 0 alone writes
// files, so the ranks need no shared filesystem for the outputs. Only rank 0's main thread and each
// worker's main thread call MPI (MPI_THREAD_FUNNELED). Without mpirun: local threads.
#include <fmt/format.h>
#include <mpi.h>

#include <cstdint>
#include <mutex>
#include <stdexcept>

#include "cell_scheduler.hpp"
#include "relsafe/sim/input_error.hpp"

namespace relsafe::cli {
namespace {

constexpr int kRequestTag = 1;  // worker → 0: "H<spec hash>" (first), "R<index>\n<record>", or "E<message>"
constexpr int kAssignTag = 2;   // 0 → worker: one long long, the next index or -1 (no more)

std::string receive_text(int source, int tag, MPI_Status* status) {
  MPI_Status probe;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &probe);
  int count = 0;
  MPI_Get_count(&probe, MPI_CHAR, &count);
  std::string text(static_cast<std::size_t>(count), '\0');
  MPI_Recv(text.data(), count, MPI_CHAR, probe.MPI_SOURCE, tag, MPI_COMM_WORLD, status);
  return text;
}

void send_text(const std::string& text, int dest, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

class MpiScheduler final : public CellScheduler {
 public:
  MpiScheduler() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiScheduler() override { MPI_Finalize(); }

  bool coordinator() const override { return rank_ == 0; }
  std::string describe(int threads) const override {
    return fmt::format("{} MPI rank{}, {} thread{} each", size_, size_ == 1 ? "" : "s", threads,
                       threads == 1 ? "" : "s");
  }
  bool go_ahead(bool ok) override {
    int flag = ok ? 1 : 0;
    MPI_Bcast(&flag, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return flag == 1;
  }

  void run(const std::vector<long long>& pending, int threads, const std::string& spec_hash,
           const EvaluateCell& evaluate, const StoreCell& store) override {
    if (rank_ == 0) {
      try {
        coordinate(pending, threads, spec_hash, evaluate, store);
      } catch (const std::exception& e) {
        fmt::print(stderr, "relsafe: error: {}\n", e.what());
        MPI_Abort(MPI_COMM_WORLD, dynamic_cast<const InputError*>(&e) ? 2 : 70);
      }
    } else {
      work(threads, spec_hash, evaluate);
    }
  }

 private:
  void coordinate(const std::vector<long long>& pending, int threads, const std::string& spec_hash,
                  const EvaluateCell& evaluate, const StoreCell& store) const {
    std::mutex m;
    std::size_t k = 0;
    const auto next = [&]() -> std::optional<long long> {
      std::lock_guard lock(m);
      if (k == pending.size()) return std::nullopt;
      return pending[k++];
    };
    int active = size_ - 1;  // workers not yet told to stop
    const auto serve = [&]() -> bool {
      for (int flag = 1; active > 0;) {
        MPI_Iprobe(MPI_ANY_SOURCE, kRequestTag, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
        if (!flag) break;
        MPI_Status st;
        const std::string msg = receive_text(MPI_ANY_SOURCE, kRequestTag, &st);
        const int worker = st.MPI_SOURCE;
        if (msg.empty()) throw std::runtime_error(fmt::format("empty message from rank {}", worker));
        if (msg[0] == 'E') throw InputError(fmt::format("rank {}", worker), "", msg.substr(1));
        if (msg[0] == 'H' && msg.substr(1) != spec_hash)
          throw InputError("mpirun", "",
                           fmt::format("rank {} read a different spec (hash {}, rank 0: {}): every rank must see "
                                       "the same spec and base files",
                                       worker, msg.substr(1), spec_hash));
        if (msg[0] == 'R') {
          const auto nl = msg.find('\n');
          store(std::stoll(msg.substr(1, nl - 1)), msg.substr(nl + 1));
        }
        long long index = next().value_or(-1);
        MPI_Send(&index, 1, MPI_LONG_LONG, worker, kAssignTag, MPI_COMM_WORLD);
        if (index < 0) --active;
      }
      return active > 0;
    };
    run_local_cells(threads, next, evaluate, store, serve);
  }

  void work(int threads, const std::string& spec_hash, const EvaluateCell& evaluate) {
    // This rank's threads take indices from rank 0 one at a time; the main thread talks to rank 0.
    std::string message = "H" + spec_hash;
    (void)threads;  // one request in flight per worker rank: its threads would only wait for it
    for (;;) {
      send_text(message, 0, kRequestTag);
      long long index = -1;
      MPI_Recv(&index, 1, MPI_LONG_LONG, 0, kAssignTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (index < 0) return;
      try {
        message = fmt::format("R{}\n{}", index, evaluate(index));
      } catch (const std::exception& e) {
        send_text(std::string("E") + e.what(), 0, kRequestTag);
        return;  // rank 0 aborts the run
      }
    }
  }

  int rank_ = 0, size_ = 1;
};

}  // namespace

std::unique_ptr<CellScheduler> make_cell_scheduler() {
  if (launcher_world_size() > 0) return std::make_unique<MpiScheduler>();
  return make_local_scheduler();
}

}  // namespace relsafe::cli
