#include "estimation/uncertainty/predictive_intervals.h"

#include <cmath>

namespace d2tsc {

std::string LaneCycleErrorClass(unsigned flags) {
  if (flags & kFlagOversaturated) return "oversaturated";
  if (flags & kFlagBeyondRange) return "beyond_range";
  return "in_range";
}

std::string IntervalErrorClass(bool any_oversaturated) {
  return any_oversaturated ? "oversaturated" : "in_range";
}

PredictiveIntervalSummary AttachPredictiveIntervals(
    const IntervalCalibration& cal, std::vector<LaneCycleEstimate>* estimates,
    std::vector<IntervalReward>* rewards) {
  PredictiveIntervalSummary s;
  if (cal.empty()) return s;
  for (LaneCycleEstimate& e : *estimates) {
    if (e.status != FitStatus::kOk) continue;
    const std::string c = LaneCycleErrorClass(e.flags);
    // The points validate compares: the median queue, the mean delay.
    e.max_queue_predictive =
        cal.Predict("max_queue_m", c, e.max_queue_m.q50, e.max_queue_m.sd);
    e.delay_predictive =
        cal.Predict("delay_veh_s", c, e.delay_veh_s.mean, e.delay_veh_s.sd);
    s.lane_cycles += e.max_queue_predictive.valid;
  }
  for (IntervalReward& r : *rewards) {
    const PosteriorSummary& t = r.total_delay_veh_s;
    r.total_delay_predictive =
        cal.Predict("interval_delay_veh_s",
                    IntervalErrorClass(r.any_oversaturated), t.mean, t.sd);
    if (!r.total_delay_predictive.valid) continue;
    ++s.intervals;
    // The total's error carried to the ratios: delay per vehicle is the
    // total over a known flow; the flow-weighted reward is taken to share
    // the total's relative error.
    r.delay_per_vehicle_predictive = r.reward_predictive =
        r.total_delay_predictive;
    for (size_t i = 0; i < kPredictiveLevels.size(); ++i) {
      const double rel =
          t.mean > 0 ? r.total_delay_predictive.q[i] / t.mean : std::nan("");
      r.delay_per_vehicle_predictive.q[i] =
          r.flow_veh > 0 ? r.total_delay_predictive.q[i] / r.flow_veh
                         : std::nan("");
      r.reward_predictive.q[i] = r.reward_flow_weighted.mean * rel;
    }
  }
  return s;
}

}  // namespace d2tsc
