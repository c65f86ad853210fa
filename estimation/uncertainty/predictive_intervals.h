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

// The error class of a lane-cycle's `quantity` (max_queue_m or
// delay_veh_s), from its flags: oversaturated | beyond_range | in_range
// (in that precedence), and for the delay the oversaturated class split by
// how long the estimate says the queue was: oversaturated_at_storage (flag
// at_storage), oversaturated_long (long_queue: twice the range or more),
// oversaturated_beyond_range (split off: ..._nearly_cleared, the flag
// nearly_cleared: most such cycles cleared in truth), oversaturated. A jam's
// delay error grows with what the counts did not see: one scale for all of them
// made the intervals too wide for jams just past the range and too narrow at
// the lane's end (ACCURACY.md, "Intervals"). The queue keeps the three classes:
// its lane-end truths are lower bounds, left out of its fit, so an
// at-storage class would be fitted on the false alarms alone.
std::string LaneCycleErrorClass(const std::string& quantity, unsigned flags);
// The class a finer one falls back to in a calibration without it (one
// fitted before the split): oversaturated_beyond_range for its
// nearly_cleared part, oversaturated for the other oversaturated_* classes,
// else the class itself.
std::string ParentErrorClass(const std::string& error_class);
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
