// MpiWorld: `d2tsc label` across the processes of an MPI job (Open MPI's C
// API). Rank 0 keeps the shards in largest-first order and hands the next
// one to whichever rank asks (dynamic scheduling: a rank that drew small
// shards asks again sooner); each rank fits its shard on its own cores, and
// rank 0 fits shards too, on a second thread beside the one that answers.
// Finished shards' outcomes travel back with the next request, so rank 0
// ends with every outcome. Waiting ranks probe and sleep instead of
// spinning in MPI's blocking receive, which keeps a loaded node's cores for
// the ranks that work.
#ifndef D2TSC_APPS_MPI_SHARD_SCHEDULE_H_
#define D2TSC_APPS_MPI_SHARD_SCHEDULE_H_

#include <vector>

#include "apps/shard_schedule.h"

namespace d2tsc {

// True when a launcher (mpirun, srun) started this process: it set Open
// MPI's or PMI's rank variables.
bool LaunchedByMpi();
// True when this build has MPI (Open MPI found at configure time).
bool MpiAvailable();

class MpiWorld {
 public:
  // Initialises MPI (only the main thread calls it); throws OptionError
  // ("mpi") when the build has no MPI.
  MpiWorld();
  ~MpiWorld();
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  // Ranks of this job on this machine (they share its cores).
  int local_size() const { return local_size_; }

  // Runs every shard of `order` on some rank. Returns every outcome on rank
  // 0, in completion order, and nothing on the others; `observe` runs on
  // rank 0 only.
  std::vector<ShardOutcome> RunShards(const std::vector<int>& order,
                                      const ShardRunner& run,
                                      const ShardObserver& observe);

 private:
  int rank_ = 0, size_ = 1, local_size_ = 1;
};

}  // namespace d2tsc

#endif  // D2TSC_APPS_MPI_SHARD_SCHEDULE_H_
