#include "apps/mpi_shard_schedule.h"

#include <chrono>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include "estimation/io/input_error.h"

#ifdef D2TSC_HAVE_MPI
#include <mpi.h>
#endif

namespace d2tsc {

bool LaunchedByMpi() {
  for (const char* name :
       {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

#ifndef D2TSC_HAVE_MPI

bool MpiAvailable() { return false; }

MpiWorld::MpiWorld() {
  throw OptionError("mpi",
                    "this build of d2tsc has no MPI (install libopenmpi-dev "
                    "with ./setup.sh and rebuild)");
}
MpiWorld::~MpiWorld() = default;
std::vector<ShardOutcome> MpiWorld::RunShards(const std::vector<int>&,
                                              const ShardRunner&,
                                              const ShardObserver&) {
  return {};
}

#else

namespace {

constexpr int kTagRequest = 1;  // a rank asks, with its last outcome
constexpr int kTagAssign = 2;   // rank 0 answers with a shard, or -1: stop
constexpr auto kPoll = std::chrono::milliseconds(2);

void Check(int code, const char* what) {
  if (code != MPI_SUCCESS)
    throw std::runtime_error(std::string("MPI call failed: ") + what);
}

// Waits for a message from `source` with `tag` without spinning a core.
void WaitForMessage(int source, int tag, MPI_Status* status) {
  for (int flag = 0;;) {
    Check(MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, status), "MPI_Iprobe");
    if (flag) return;
    std::this_thread::sleep_for(kPoll);
  }
}

}  // namespace

bool MpiAvailable() { return true; }

MpiWorld::MpiWorld() {
  int provided = 0;
  Check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided),
        "MPI_Init_thread");
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_,
                      MPI_INFO_NULL, &local);
  MPI_Comm_size(local, &local_size_);
  MPI_Comm_free(&local);
}

MpiWorld::~MpiWorld() { MPI_Finalize(); }

std::vector<ShardOutcome> MpiWorld::RunShards(const std::vector<int>& order,
                                              const ShardRunner& run,
                                              const ShardObserver& observe) {
  if (size_ == 1) return RunShardsInProcess(order, run, observe);
  if (rank_ != 0) {
    std::string last;  // empty on the first request
    for (;;) {
      Check(MPI_Send(last.data(), static_cast<int>(last.size()), MPI_CHAR, 0,
                     kTagRequest, MPI_COMM_WORLD),
            "MPI_Send");
      MPI_Status status;
      WaitForMessage(0, kTagAssign, &status);
      int shard = -1;
      Check(MPI_Recv(&shard, 1, MPI_INT, 0, kTagAssign, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE),
            "MPI_Recv");
      if (shard < 0) return {};
      ShardOutcome o = run(shard);
      o.rank = rank_;
      last = o.Serialize();
    }
  }

  std::mutex mutex;
  std::size_t next = 0;
  std::deque<ShardOutcome> local_done;
  auto Take = [&]() -> int {
    std::lock_guard<std::mutex> lock(mutex);
    return next < order.size() ? order[next++] : -1;
  };
  std::thread worker([&] {
    for (int shard = Take(); shard >= 0; shard = Take()) {
      ShardOutcome o = run(shard);
      std::lock_guard<std::mutex> lock(mutex);
      local_done.push_back(std::move(o));
    }
  });
  std::vector<ShardOutcome> outcomes;
  auto Record = [&](ShardOutcome o) {
    outcomes.push_back(std::move(o));
    if (observe) observe(outcomes.back());
  };
  auto DrainLocal = [&] {
    std::deque<ShardOutcome> done;
    {
      std::lock_guard<std::mutex> lock(mutex);
      done.swap(local_done);
    }
    for (ShardOutcome& o : done) Record(std::move(o));
  };
  try {
    for (int active = size_ - 1; active > 0;) {
      int flag = 0;
      MPI_Status status;
      Check(MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag,
                       &status),
            "MPI_Iprobe");
      if (!flag) {
        DrainLocal();
        std::this_thread::sleep_for(kPoll);
        continue;
      }
      int length = 0;
      MPI_Get_count(&status, MPI_CHAR, &length);
      std::string text(static_cast<std::size_t>(length), '\0');
      Check(MPI_Recv(text.data(), length, MPI_CHAR, status.MPI_SOURCE,
                     kTagRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
            "MPI_Recv");
      if (!text.empty()) Record(ShardOutcome::Parse(text));
      int shard = Take();
      Check(MPI_Send(&shard, 1, MPI_INT, status.MPI_SOURCE, kTagAssign,
                     MPI_COMM_WORLD),
            "MPI_Send");
      if (shard < 0) --active;
    }
  } catch (...) {
    worker.join();
    throw;
  }
  worker.join();
  DrainLocal();
  return outcomes;
}

#endif

}  // namespace d2tsc
