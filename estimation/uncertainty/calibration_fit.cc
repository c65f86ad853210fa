#include "estimation/uncertainty/calibration_fit.h"

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "estimation/uncertainty/predictive_intervals.h"

namespace d2tsc {

IntervalCalibration FitIntervalCalibration(
    const ValidationResult& r, const IntervalCalibrationOptions& o) {
  o.Validate();
  std::map<std::pair<std::string, std::string>, std::vector<CalibrationRow>>
      rows;
  for (const JoinedLaneCycle& j : r.lane_cycles) {
    // The flags validate keeps are the estimate's names.
    const unsigned flags = FlagsFromNames(j.flags);
    // The lane end's truths, a lower bound, are left out of the queue's fit.
    if (j.regime != "lane_end" && std::isfinite(j.queue_m))
      rows[{"max_queue_m", LaneCycleErrorClass("max_queue_m", flags)}]
          .push_back({j.queue_m, std::isfinite(j.queue_sd) ? j.queue_sd : 0.0,
                      j.true_queue_m, j.day});
    if (std::isfinite(j.delay))
      rows[{"delay_veh_s", LaneCycleErrorClass("delay_veh_s", flags)}]
          .push_back({j.delay, std::isfinite(j.delay_sd) ? j.delay_sd : 0.0,
                      j.true_delay_veh_s, j.day});
  }
  for (const JoinedInterval& in : r.intervals)
    if (std::isfinite(in.delay))
      rows[{"interval_delay_veh_s", IntervalErrorClass(in.any_oversaturated)}]
          .push_back({in.delay, std::isfinite(in.delay_sd) ? in.delay_sd : 0.0,
                      in.true_delay_veh_s, in.day});
  IntervalCalibration cal;
  for (const auto& [key, v] : rows)
    cal.Add(FitDiscrepancyClass(key.first, key.second, v, o));
  return cal;
}

}  // namespace d2tsc
