#pragma once
// Who computes which cell of a sweep (docs/sweep.md, "Scale-out"). One process: `threads` local threads
// take the next pending index. Under mpirun (a build with MPI): rank 0 hands out indices on demand to
// every rank's threads (its own included) and receives each finished cell as its record text; only
// rank 0 touches the output directory. Which implementation is built is CMake's choice
// (cell_scheduler_mpi.cpp or cell_scheduler_single.cpp); the command sees only this interface.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace relsafe::cli {

/// Computes cell `index`'s record (on any thread, any process).
using EvaluateCell = std::function<std::string(long long index)>;
/// Takes a finished cell's record (on the coordinator's main thread only, one at a time).
using StoreCell = std::function<void(long long index, const std::string& record)>;

class CellScheduler {
 public:
  virtual ~CellScheduler() = default;
  /// True in the process that owns the output directory (the only process, or rank 0).
  virtual bool coordinator() const = 0;
  /// "1 process, 2 threads", "3 MPI ranks, 1 thread each".
  virtual std::string describe(int threads) const = 0;
  /// Collective: the coordinator says whether the sweep goes ahead (its output directory is ready);
  /// every process returns the coordinator's answer.
  virtual bool go_ahead(bool ok) = 0;
  /// Computes every index of `pending` (meaningful on the coordinator; the others get theirs from it)
  /// with `threads` threads per process. `spec_hash` must be the same in every process.
  virtual void run(const std::vector<long long>& pending, int threads, const std::string& spec_hash,
                   const EvaluateCell& evaluate, const StoreCell& store) = 0;
};

/// The scheduler of this process: MPI when launched by mpirun and built with MPI, else local threads.
/// Throws InputError when launched by mpirun with more than one process in a build without MPI.
std::unique_ptr<CellScheduler> make_cell_scheduler();

/// One process, `threads` local threads (what make_cell_scheduler returns outside mpirun).
std::unique_ptr<CellScheduler> make_local_scheduler();

/// The local part of every scheduler: `threads` threads evaluate the indices that `next` hands out
/// (nullopt: no more) while the calling thread stores each finished cell and, between results, calls
/// `poll` (the MPI coordinator's service; returns false once it has nothing left to serve). An
/// exception in a thread stops the hand-out and is rethrown here.
void run_local_cells(int threads, const std::function<std::optional<long long>()>& next, const EvaluateCell& evaluate,
                     const StoreCell& store, const std::function<bool()>& poll = {});

/// The number of processes an MPI launcher started this one among (OMPI_COMM_WORLD_SIZE, PMI_SIZE), or 0.
int launcher_world_size();

}  // namespace relsafe::cli
