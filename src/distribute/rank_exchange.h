// The processes one bake is shared among, behind an interface with no MPI
// type in it: the ranks of an MPI job (mpi_ranks.cpp, the one file that
// includes mpi.h, built with AOBOX_MPI), or none (no_mpi_ranks.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace aobox {

class RankExchange {
 public:
  virtual ~RankExchange() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Every rank's bytes, in rank order. Collective: every rank calls it, in
  // the same order. Counts what this rank sent and received.
  virtual std::vector<std::vector<uint8_t>> all_gather(const std::vector<uint8_t>& mine) = 0;
  // Stops every rank of the job with `exit_code` (after the caller printed why).
  [[noreturn]] virtual void abort(int exit_code) = 0;

  uint64_t bytes_sent = 0, bytes_received = 0;
  // Wall time inside all_gather: the transfer and the wait for the slowest rank.
  double seconds = 0;
};

// Whether this aobox was built with MPI (AOBOX_MPI).
bool built_with_mpi();

// When mpirun (or another MPI launcher) started this process and aobox was
// built with MPI: initialises MPI and returns the job's ranks (MPI is
// finalised when the object is destroyed). Otherwise null: one process.
std::unique_ptr<RankExchange> join_mpi_job(int& argc, char**& argv);

}  // namespace aobox
