// PerformanceMeasures: the numbers a traffic engineer reports, from the
// lane-cycle estimates, following HCM's signalized-intersection
// conventions: per lane, movement (approach and movement), approach and
// intersection, per 15 min, per hour and per day, with clock times:
//  - vehicles served (the cycle flows) and vehicle-hours of delay;
//  - control delay per vehicle, s/veh = total delay / vehicles served (the
//    model's delay is the time lost by every vehicle on the lane in the
//    cycle; over a period it equals the served vehicles' control delay);
//  - level of service from the control delay (HCM 6 exhibit 19-8: A <= 10,
//    B <= 20, C <= 35, D <= 55, E <= 80, F above; F also when v/c > 1);
//  - v/c, arrivals over capacity: sum(v_n C) / sum(v_s g) over the
//    period's lane-cycles (posterior means of the arrival rate and
//    saturation flow, C the cycle, g the green);
//  - the 50th and 95th percentile of the max queue over the period's
//    lane-cycles (HCM's percentile back of queue, here over cycles rather
//    than from a distribution), the largest, and the share of lane-cycles
//    whose queue exceeds the lane's storage (spillback into the upstream
//    link) when storage_m is known.
// Free right turns (unsignalized lanes) are not in any group.
#ifndef D2TSC_ESTIMATION_ENGINEERING_PERFORMANCE_MEASURES_H_
#define D2TSC_ESTIMATION_ENGINEERING_PERFORMANCE_MEASURES_H_

#include <string>
#include <vector>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/io/intersection.h"

namespace d2tsc {

struct PerformanceOptions {
  // Periods, s: 900 (HCM's analysis period) and 3600; the day is always
  // added.
  std::vector<double> periods_s = {900.0, 3600.0};
  // Clock times are seconds after this midnight offset, s (0: the data's
  // time 0 is midnight).
  double midnight_s = 0.0;
  void Validate() const;  // throws OptionError naming the field
};

struct PerformanceRow {
  std::string level;   // lane | movement | approach | intersection
  std::string group;   // lane id, "N through", "N", "all"
  std::string period;  // 15min | 60min | day (named from periods_s)
  double start_s = 0.0, end_s = 0.0;
  int lane_cycles = 0;    // fitted lane-cycles (by cycle start in the period)
  int not_fitted = 0;     // lane-cycles of the period without an estimate
  double vehicles = 0.0;  // served, veh
  double delay_veh_h = 0.0;
  double control_delay_s_veh = 0.0;  // NaN without vehicles
  std::string los;                   // A-F, "-" without vehicles
  double v_c = 0.0;
  double queue_p50_m = 0.0, queue_p95_m = 0.0, queue_max_m = 0.0;
  double spillback_share = 0.0;  // NaN where storage is unknown
};

// HCM's level of service of a signalized lane group.
std::string LevelOfService(double control_delay_s_veh, double v_c);

std::vector<PerformanceRow> ComputePerformance(
    const Intersection& intersection, const std::vector<LaneCycle>& cycles,
    const std::vector<LaneCycleEstimate>& estimates,
    const PerformanceOptions& options);

// performance.csv: `#` lines define every column.
void WritePerformanceCsv(const std::string& path, const std::string& header,
                         const std::vector<PerformanceRow>& rows,
                         const PerformanceOptions& options);

// "07:45" for a time in s (after options.midnight_s), days wrapping.
std::string ClockTime(double t_s, double midnight_s = 0.0);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_ENGINEERING_PERFORMANCE_MEASURES_H_
