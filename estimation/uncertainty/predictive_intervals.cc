#include "estimation/uncertainty/predictive_intervals.h"

#include <cmath>

namespace d2tsc {

std::string LaneCycleErrorClass(const std::string& quantity, unsigned flags) {
  if (flags & kFlagOversaturated) {
    if (quantity != "delay_veh_s") return "oversaturated";
    if (flags & kFlagAtStorage) return "oversaturated_at_storage";
    if (flags & kFlagLongQueue) return "oversaturated_long";
    if (flags & kFlagBeyondRange)
      return flags & kFlagNearlyCleared
                 ? "oversaturated_beyond_range_nearly_cleared"
                 : "oversaturated_beyond_range";
    return "oversaturated";
  }
  if (flags & kFlagBeyondRange) return "beyond_range";
  return "in_range";
}

std::string ParentErrorClass(const std::string& c) {
  if (c == "oversaturated_beyond_range_nearly_cleared")
    return "oversaturated_beyond_range";
  return c.rfind("oversaturated_", 0) == 0 ? "oversaturated" : c;
}

namespace {

// The class's quantiles, or the nearest ancestor's that the calibration
// has (one fitted before a split lacks the finer class).
PredictiveQuantiles PredictInClass(const IntervalCalibration& cal,
                                   const std::string& quantity, unsigned flags,
                                   double point, double sd) {
  std::string c = LaneCycleErrorClass(quantity, flags);
  for (std::string parent = ParentErrorClass(c);
       !cal.HasClass(quantity, c) && parent != c; parent = ParentErrorClass(c))
    c = parent;
  return cal.Predict(quantity, c, point, sd);
}

}  // namespace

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
    // The points validate compares: the median queue, the mean delay.
    e.max_queue_predictive = PredictInClass(
        cal, "max_queue_m", e.flags, e.max_queue_m.q50, e.max_queue_m.sd);
    e.delay_predictive = PredictInClass(cal, "delay_veh_s", e.flags,
                                        e.delay_veh_s.mean, e.delay_veh_s.sd);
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
