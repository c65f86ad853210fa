#include "fd_calibration/fd_observed_points.h"

#include <cmath>

#include "estimation/io/csv_field.h"
#include "estimation/io/csv_reader.h"
#include "estimation/io/estimate_writer.h"
#include "estimation/io/output_file.h"

namespace d2tsc {

FdObservedPoints ObservedFdPoints(const Intersection& x,
                                  const std::vector<LaneCycle>& cycles) {
  FdObservedPoints out;
  for (const LaneCycle& c : cycles) {
    const Lane& lane = x.lanes[c.lane];
    if (!c.flow_complete || !(c.green_s > 0) || !(lane.detection_range_m > 0))
      continue;
    double sum = 0.0;
    int n = 0;
    for (size_t i = 0; i < c.t_s.size(); ++i)
      if (c.t_s[i] >= c.red_s) sum += c.count_veh[i], ++n;
    if (n == 0) continue;
    out[lane.id].push_back(
        {c.start_s, 1000.0 * sum / n / lane.detection_range_m,
         3600.0 * std::max(0.0, c.cycle_flow_veh) / c.green_s});
  }
  return out;
}

void WriteFdPointsCsv(const std::string& path, const std::string& header,
                      const FdObservedPoints& points) {
  OutputFile file(path);
  std::ostream& out = file.stream();
  out << header << "# one row per lane-cycle with a complete flow\n"
      << "# lane: lane id; cycle_start_s: start of the lane's red, s\n"
      << "# density_veh_km: mean 5-s count over the green / detection range, "
         "veh/km\n"
      << "# flow_veh_h: the cycle's stop-line flow / its green, veh/h\n"
      << "lane,cycle_start_s,density_veh_km,flow_veh_h\n";
  for (const auto& [lane, rows] : points)
    for (const FdObservedPoint& p : rows)
      out << CsvField(lane) << ',' << FormatNumber(p.cycle_start_s) << ','
          << FormatNumber(p.density_veh_km) << ',' << FormatNumber(p.flow_veh_h)
          << '\n';
  file.Commit();
}

FdObservedPoints ReadFdPointsCsv(const std::string& path) {
  CsvReader csv(path);
  csv.RequireHeader({"lane", "cycle_start_s", "density_veh_km", "flow_veh_h"});
  FdObservedPoints out;
  while (csv.Next())
    out[csv.Text(0)].push_back({csv.Number(1), csv.Number(2), csv.Number(3)});
  return out;
}

}  // namespace d2tsc
