// Reward per flow interval (DESIGN.md §10). Over the fitted lane-cycles whose
// midpoint falls in interval t (signalized lanes only):
//   paper's reward  r_t = sum d_{l,c} x^{f,c}_l / sum x^{f,c}_l   (veh s)
//   per vehicle         = sum d_{l,c} / sum x^{f,c}_l             (s/veh)
// Means use every posterior draw; the 5/95% bounds use the thinned draws,
// summed draw by draw across lanes and across a lane's cycles that do not
// share a jam. A lane's cycles linked by a carried residual (the earlier
// one flagged oversaturated) err together: the later one's prior is the
// earlier one's residual, and the counts of a jammed range barely correct
// it. Their draws are added rank by rank (comonotone: the j-th smallest
// with the j-th smallest), in the order of the jam's first cycle's draws so
// that the sum stays independent of other lanes'. Summed independently,
// the 90% intervals of model-generated days' jammed 5-min totals covered
// 0.64 of their truths.
// RL maximises -delay; normalisation is the learner's business.
#ifndef D2TSC_ESTIMATION_REWARDS_REWARD_H_
#define D2TSC_ESTIMATION_REWARDS_REWARD_H_

#include <cstdint>
#include <vector>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/lane_cycle_fit.h"

namespace d2tsc {

struct IntervalReward {
  double interval_start_s = 0.0;
  int lane_cycles = 0;    // lane-cycles in the interval
  int fitted = 0;         // of which fitted and used
  int flagged = 0;        // of the fitted, with any flag
  double flow_veh = 0.0;  // sum of cycle flows of the fitted lane-cycles
  PosteriorSummary total_delay_veh_s;
  PosteriorSummary reward_flow_weighted;  // the paper's r_t
  PosteriorSummary delay_per_vehicle_s;
  // Predictive quantiles with the model's error (estimation/uncertainty).
  PredictiveQuantiles total_delay_predictive, reward_predictive,
      delay_per_vehicle_predictive;
  bool any_oversaturated = false;  // a fitted lane-cycle flagged so
};

struct RewardOptions {
  // Correlation of the normal scores that pair the draws of different
  // lanes' jams in one interval (0: independent, each jam's draws in their
  // own order; 1: comonotone). Chosen on model-generated training days
  // (ACCURACY.md, "Jams of different lanes err together").
  double jam_lane_correlation = 0.3;
  // Seed of the latent scores; every interval's and jam's stream derives
  // from it, the interval's start and the jam's lane and cycle.
  std::uint64_t seed = 1;
  void Validate() const;  // throws OptionError naming the field
};

std::vector<IntervalReward> ComputeRewards(
    const std::vector<LaneCycle>& cycles,
    const std::vector<LaneCycleEstimate>& estimates,
    const RewardOptions& options = {});

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_REWARDS_REWARD_H_
