// The build without MPI (AOBOX_MPI off or MPI not found): every bake is one
// process; --shard still divides work between processes that never talk.
#include <cstdlib>

#include "core/error.h"
#include "distribute/rank_exchange.h"

namespace aobox {

bool built_with_mpi() { return false; }

// Started by mpirun with more than one rank, every rank would bake the
// whole job and write the same files: refused, with what to do instead.
std::unique_ptr<RankExchange> join_mpi_job(int&, char**&) {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    const char* size = std::getenv(name);
    if (size && std::atoi(size) > 1)
      throw Error(ErrorCode::usage,
                  "this aobox was built without MPI: rebuild with libopenmpi-dev installed (AOBOX_MPI), or "
                  "split the bake with --shard i/N");
  }
  return nullptr;
}

}  // namespace aobox
