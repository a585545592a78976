// `nauplius-atlas`: `nauplius atlas` on MPI ranks (docs/cli.md "atlas", docs/methods.md §M9),
// `mpirun -np N nauplius-atlas --bc ... --grid ... [--out DIR]`. Tiles come from one counter
// in an MPI window (MPI_Fetch_and_op, so a rank that is free takes the next tile); records are
// exchanged with MPI_Allgatherv; rank 0 verifies every received site again, runs the rounds and
// writes the outputs. Same options, JSON and exit statuses as `nauplius atlas`; the map equals
// the one-process map point by point.
//
// MPI_Comm_rank, MPI_Init and MPI_Finalize are called by their profiling names (PMPI_*): the
// sequential MUMPS that Debian's Ipopt links (libmumps_common_seq) exports stubs of exactly
// these three (MPI_Comm_rank always answers 0), which the dynamic linker may pick before
// OpenMPI's. PMPI_* exist only in OpenMPI. (Found: both ranks of `mpirun -np 2` said rank 0.)
#include <mpi.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <string>
#include <vector>

#include "nauplius/cli/atlas_command.h"
#include "nauplius/cli/command_support.h"
#include "nauplius/core/errors.h"
#include "nauplius/core/heap_reuse.h"

namespace {

class MpiCluster final : public nauplius::shooting::AtlasCluster {
 public:
  MpiCluster() {
    PMPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Win_allocate(rank_ == 0 ? sizeof(int) : 0, sizeof(int), MPI_INFO_NULL, MPI_COMM_WORLD,
                     &counter_memory_, &window_);
    if (rank_ == 0) {
      MPI_Win_lock(MPI_LOCK_EXCLUSIVE, 0, 0, window_);
      *counter_memory_ = 0;
      MPI_Win_unlock(0, window_);
    }
    MPI_Barrier(MPI_COMM_WORLD);
  }
  ~MpiCluster() override { MPI_Win_free(&window_); }
  MpiCluster(const MpiCluster&) = delete;
  MpiCluster& operator=(const MpiCluster&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }

  int NextTask() override {
    const int one = 1;
    int value = 0;
    MPI_Win_lock(MPI_LOCK_SHARED, 0, 0, window_);
    MPI_Fetch_and_op(&one, &value, MPI_INT, 0, 0, MPI_SUM, window_);
    MPI_Win_unlock(0, window_);
    return value;
  }

  std::vector<std::string> AllGather(const std::string& mine) override {
    const int length = static_cast<int>(mine.size());
    std::vector<int> lengths(static_cast<std::size_t>(size_)),
        offsets(static_cast<std::size_t>(size_));
    MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
    int total = 0;
    for (int r = 0; r < size_; ++r)
      offsets[std::size_t(r)] = total, total += lengths[std::size_t(r)];
    std::string all(std::size_t(total), '\0');
    MPI_Allgatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(),
                   MPI_CHAR, MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (int r = 0; r < size_; ++r)
      out.push_back(
          all.substr(std::size_t(offsets[std::size_t(r)]), std::size_t(lengths[std::size_t(r)])));
    return out;
  }

 private:
  int rank_ = 0, size_ = 1;
  int* counter_memory_ = nullptr;
  MPI_Win window_{};
};

}  // namespace

int main(int argc, char** argv) {
  using namespace nauplius;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  int status = cli::kExitSuccess;
  {
    MpiCluster cluster;
    const bool lead = cluster.rank() == 0;
    cli::InstallInterruptHandler();
    core::KeepFreedMemoryForReuse();  // core/heap_reuse.h: faster solves
    CLI::App app{"nauplius-atlas: `nauplius atlas` on MPI ranks (mpirun -np N nauplius-atlas ...)",
                 "nauplius-atlas"};
    cli::AtlasCommandOptions options;
    cli::AddAtlasOptions(app, options);
    try {
      app.parse(argc, argv);
      status = cli::RunAtlasCommand(options, &cluster);
    } catch (const CLI::ParseError& e) {
      // Every rank parses the same arguments, so every rank ends here: rank 0 speaks.
      if (lead)
        status = app.exit(e);
      else
        status = e.get_exit_code();
      if (status != 0) status = cli::kExitBadInput;
    } catch (const core::InputError& e) {
      if (lead) std::cerr << "nauplius-atlas: " << e.what() << '\n';
      status = cli::kExitBadInput;
    } catch (const std::exception& e) {
      // A failure on one rank while the others wait in a collective: end them all.
      std::cerr << "nauplius-atlas: failed on rank " << cluster.rank() << ": " << e.what() << '\n';
      MPI_Abort(MPI_COMM_WORLD, cli::kExitNotConverged);
    }
  }
  PMPI_Finalize();
  return status;
}
