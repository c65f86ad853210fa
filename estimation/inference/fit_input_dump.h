// FitInputDump: what every Newell lane-cycle fit by MH was given, written as
// JSON lines, so that an independent implementation of the sampler and its
// summaries (experiments/numpy_peer.py, the peer benchmark of issue 19) can
// run the same work on the same posteriors: the counts, the lane's GP
// factor, the density's prior terms, the box, the Laplace approximation,
// and the C++'s log density and draw quantities at a few points, against
// which the port is checked. The forward and backward passes (what each
// cycle's priors are) stay the C++'s: the dump holds their results.
//
// A lane-cycle refitted by the backward pass replaces its first record, so
// the dump describes the fits whose estimates infer writes. The file is the
// same whatever the thread count: records are written in (lane, start)
// order and factors numbered in that order.
#ifndef D2TSC_ESTIMATION_INFERENCE_FIT_INPUT_DUMP_H_
#define D2TSC_ESTIMATION_INFERENCE_FIT_INPUT_DUMP_H_

#include <map>
#include <mutex>
#include <string>
#include <utility>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/mh_sampler.h"
#include "estimation/inference/newell_fit.h"
#include "estimation/model/gp_likelihood.h"

namespace d2tsc {

class FitInputDump {
 public:
  // Records one fit's inputs. `laplace` is null where the chains had no
  // Laplace approximation (they then adapt a random walk, which the peer
  // does not port). Thread safe.
  void Add(const LaneCycle& cycle, const std::string& lane_id,
           const GpFactor& factor, const NewellLane& lane,
           const NewellCycle& geometry, const NewellCycleDensity& target,
           const NewellQuantities& quantities, const Box& box,
           const LaplaceProposal* laplace, bool correct_to_counts);
  // Writes one line per distinct GP factor ({"factor": id, ...}), then one
  // per lane-cycle ({"lane": ..., "factor": id, ...}). The factors must
  // still be alive. Written to a temporary name and renamed when complete
  // (OutputFile); throws OutputError when it cannot be. Returns the
  // lane-cycles written.
  int Write(const std::string& path) const;

 private:
  struct Record {
    const GpFactor* factor = nullptr;
    std::string body;  // the JSON object's members after "factor"
  };
  mutable std::mutex mu_;
  std::map<std::pair<int, double>, Record> records_;  // by (lane, start)
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_FIT_INPUT_DUMP_H_
