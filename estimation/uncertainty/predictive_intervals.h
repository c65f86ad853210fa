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

// oversaturated | beyond_range | in_range, from a lane-cycle's flags (in
// that precedence). at_storage is not a class of its own: fitted as one on
// the training days (where 96% of its lane-cycles were at the lane's end)
// it missed the test days' false alarms (24% of them, their true delay
// 1 500 veh s below the estimate): 90% coverage 0.69 -> 0.18 there, and no
// gain where the queue did reach the lane's end (0.86 either way).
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
