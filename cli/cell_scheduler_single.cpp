// The scheduler of a build without MPI: one process, local threads. Started by mpirun with several
// processes, it refuses rather than let them all write the same output directory.
#include <fmt/format.h>

#include "cell_scheduler.hpp"
#include "relsafe/sim/input_error.hpp"

namespace relsafe::cli {
std::unique_ptr<CellScheduler> make_cell_scheduler() {
  if (const int n = launcher_world_size(); n > 1)
    throw InputError(
        "mpirun", "",
        fmt::format("this relsafe was built without MPI, so {} processes would each run the whole sweep into the "
                    "same directory; run one process (--threads T), or --shard i/N per process and sweep-merge",
                    n));
  return make_local_scheduler();
}

}  // namespace relsafe::cli
