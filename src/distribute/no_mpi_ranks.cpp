// The build without MPI (AOBOX_MPI off or MPI not found): every bake is one
// process; --shard still divides work between processes that never talk.
#include "distribute/rank_exchange.h"

namespace aobox {

bool built_with_mpi() { return false; }

std::unique_ptr<RankExchange> join_mpi_job(int&, char**&) { return nullptr; }

}  // namespace aobox
