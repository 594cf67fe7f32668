// Adapter: Open MPI (or any MPI) for RankExchange. The only file that
// includes mpi.h; only the main thread calls MPI (MPI_THREAD_FUNNELED), the
// worker threads never do.
#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdlib>

#include "core/error.h"
#include "distribute/rank_exchange.h"

namespace aobox {

namespace {

// MPI counts are ints: larger exchanges go as broadcasts of chunks this size.
constexpr size_t kMaxMessageBytes = size_t(1) << 30;

// Set by the launchers (Open MPI's mpirun, PMIx-based srun, Hydra's mpiexec):
// without one of them this process is a plain run, and MPI is not started.
bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(name)) return true;
  return false;
}

void check(int status, const char* call) {
  if (status != MPI_SUCCESS) throw Error(ErrorCode::internal, std::string("MPI: ") + call + " failed");
}

class MpiRanks final : public RankExchange {
 public:
  MpiRanks(int& argc, char**& argv) {
    int provided = 0;
    check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiRanks() override { MPI_Finalize(); }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  std::vector<std::vector<uint8_t>> all_gather(const std::vector<uint8_t>& mine) override {
    const double start = MPI_Wtime();
    std::vector<unsigned long long> sizes(size_t(size_), 0);
    unsigned long long my_size = mine.size();
    check(MPI_Allgather(&my_size, 1, MPI_UNSIGNED_LONG_LONG, sizes.data(), 1, MPI_UNSIGNED_LONG_LONG, MPI_COMM_WORLD),
          "MPI_Allgather");
    size_t total = 0;
    for (unsigned long long s : sizes) total += size_t(s);
    std::vector<std::vector<uint8_t>> all(static_cast<size_t>(size_));
    for (int r = 0; r < size_; ++r) all[size_t(r)].resize(size_t(sizes[size_t(r)]));
    all[size_t(rank_)] = mine;
    if (total <= size_t(INT_MAX))
      gather_small(sizes, total, all);
    else
      gather_by_broadcasts(all);
    bytes_sent += mine.size() * size_t(size_ - 1);
    bytes_received += total - mine.size();
    seconds += MPI_Wtime() - start;
    return all;
  }

  [[noreturn]] void abort(int exit_code) override {
    MPI_Abort(MPI_COMM_WORLD, exit_code);
    std::exit(exit_code);
  }

 private:
  void gather_small(const std::vector<unsigned long long>& sizes, size_t total,
                    std::vector<std::vector<uint8_t>>& all) {
    std::vector<int> counts(static_cast<size_t>(size_)), displs(static_cast<size_t>(size_));
    for (int r = 0, at = 0; r < size_; ++r) {
      counts[size_t(r)] = int(sizes[size_t(r)]);
      displs[size_t(r)] = at;
      at += counts[size_t(r)];
    }
    std::vector<uint8_t> joined(total);
    const std::vector<uint8_t>& mine = all[size_t(rank_)];
    check(MPI_Allgatherv(mine.data(), int(mine.size()), MPI_BYTE, joined.data(), counts.data(), displs.data(), MPI_BYTE,
                         MPI_COMM_WORLD),
          "MPI_Allgatherv");
    for (int r = 0; r < size_; ++r)
      all[size_t(r)].assign(joined.begin() + displs[size_t(r)], joined.begin() + displs[size_t(r)] + counts[size_t(r)]);
  }

  void gather_by_broadcasts(std::vector<std::vector<uint8_t>>& all) {
    for (int r = 0; r < size_; ++r)
      for (size_t at = 0; at < all[size_t(r)].size(); at += kMaxMessageBytes) {
        size_t n = std::min(kMaxMessageBytes, all[size_t(r)].size() - at);
        check(MPI_Bcast(all[size_t(r)].data() + at, int(n), MPI_BYTE, r, MPI_COMM_WORLD), "MPI_Bcast");
      }
  }

  int rank_ = 0, size_ = 1;
};

}  // namespace

bool built_with_mpi() { return true; }

std::unique_ptr<RankExchange> join_mpi_job(int& argc, char**& argv) {
  if (!launched_by_mpi()) return nullptr;
  return std::make_unique<MpiRanks>(argc, argv);
}

}  // namespace aobox
