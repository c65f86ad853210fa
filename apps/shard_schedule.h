// ShardSchedule: how `d2tsc label` hands its shards to workers, and what it
// learns back. In one process the shards run one after another, each on all
// the process's threads; across MPI ranks (mpi_shard_schedule.h) rank 0
// hands them out one at a time to whichever rank asks first. Either way a
// shard's outputs depend only on its inputs and the options, never on who
// ran it or when.
#ifndef D2TSC_APPS_SHARD_SCHEDULE_H_
#define D2TSC_APPS_SHARD_SCHEDULE_H_

#include <functional>
#include <string>
#include <vector>

namespace d2tsc {

// What became of one shard.
struct ShardOutcome {
  enum class Status { kDone, kSkipped, kFailed };
  int shard = -1;  // index into the manifest's shards
  Status status = Status::kFailed;
  int exit_code = 0;  // the code `d2tsc infer` would have exited with
  int rank = 0;       // the MPI rank that ran it (0 in one process)
  double seconds = 0.0;
  long rows_read = 0, rows_kept = 0, rows_rejected = 0;
  long lane_cycles = 0, fitted = 0;
  // A failure's reason; for a done shard, why an earlier result was redone.
  std::string message;

  static const char* StatusName(Status status);
  // One line of text (no tab or line break inside a field), and back.
  std::string Serialize() const;
  static ShardOutcome Parse(const std::string& text);
};

// Runs one shard; must not throw (failures are outcomes).
using ShardRunner = std::function<ShardOutcome(int shard)>;
// Told of every outcome as it arrives, on the coordinating process's main
// thread (progress, failure lines).
using ShardObserver = std::function<void(const ShardOutcome&)>;

// Runs every shard of `order` in turn; returns the outcomes in completion
// order.
std::vector<ShardOutcome> RunShardsInProcess(const std::vector<int>& order,
                                             const ShardRunner& run,
                                             const ShardObserver& observe);

}  // namespace d2tsc

#endif  // D2TSC_APPS_SHARD_SCHEDULE_H_
