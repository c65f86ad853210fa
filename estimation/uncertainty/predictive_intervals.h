// PredictiveIntervals: attaches the predictive quantiles of an
// IntervalCalibration to every fitted lane-cycle (max queue, delay) and
// 5-min interval (total delay, reward, delay per vehicle), picking each
// one's class from what the estimate says of itself (its flags), never from
// truth.
#ifndef D2TSC_ESTIMATION_UNCERTAINTY_PREDICTIVE_INTERVALS_H_
#define D2TSC_ESTIMATION_UNCERTAINTY_PREDICTIVE_INTERVALS_H_

#include <string>
#include <vector>

#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/rewards/reward.h"
#include "estimation/uncertainty/interval_calibration.h"

namespace d2tsc {

// at_storage | oversaturated | beyond_range | in_range, from a lane-cycle's
// flags (in that precedence).
std::string LaneCycleErrorClass(unsigned flags);
// oversaturated (any of its lane-cycles is) | in_range.
std::string IntervalErrorClass(bool any_oversaturated);

struct PredictiveIntervalSummary {
  int lane_cycles = 0;  // with predictive quantiles
  int intervals = 0;
};

PredictiveIntervalSummary AttachPredictiveIntervals(
    const IntervalCalibration& calibration,
    std::vector<LaneCycleEstimate>* estimates,
    std::vector<IntervalReward>* rewards);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_UNCERTAINTY_PREDICTIVE_INTERVALS_H_
