// FdObservedPoints: the data behind a lane's fundamental-diagram plot. Per
// lane-cycle, the mean density in the detection range over the green (mean
// count / L_dr) against the mean stop-line flow over it (cycle flow /
// green). Saturated greens sit near the capacity, greens whose queue
// cleared below it; the points show what the calibration had to go on.
// Written by `d2tsc calibrate` as fd_points.csv, read by the report.
#ifndef D2TSC_FD_CALIBRATION_FD_OBSERVED_POINTS_H_
#define D2TSC_FD_CALIBRATION_FD_OBSERVED_POINTS_H_

#include <map>
#include <string>
#include <vector>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/io/intersection.h"

namespace d2tsc {

struct FdObservedPoint {
  double cycle_start_s = 0.0;
  double density_veh_km = 0.0;  // mean count over the green / L_dr
  double flow_veh_h = 0.0;      // cycle flow / green
};

// Lane id -> its points in time order; lane-cycles without a complete flow
// or without a sample in the green give none.
using FdObservedPoints = std::map<std::string, std::vector<FdObservedPoint>>;

FdObservedPoints ObservedFdPoints(const Intersection& intersection,
                                  const std::vector<LaneCycle>& cycles);

void WriteFdPointsCsv(const std::string& path, const std::string& header,
                      const FdObservedPoints& points);
// Throws InputError naming file, line, column and value.
FdObservedPoints ReadFdPointsCsv(const std::string& path);

}  // namespace d2tsc

#endif  // D2TSC_FD_CALIBRATION_FD_OBSERVED_POINTS_H_
