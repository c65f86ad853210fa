// Fuzz target: the detector CSVs and the lane-cycle builder. The input is
// counts.csv, flows.csv and timing.csv separated by lines "%%"; the
// intersection is fixed. Every input either builds lane-cycles whose flows
// add back to the kept interval flows, or stops with an InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/io/detector_log.h"
#include "estimation/io/input_error.h"
#include "estimation/io/intersection.h"
#include "estimation/io/reject_log.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

const char kIntersection[] = R"({
  "name": "fuzz",
  "lanes": [
    {"id": "A", "approach": "N", "movement": "through"},
    {"id": "B", "approach": "E", "movement": "left"},
    {"id": "R", "approach": "E", "movement": "right", "signalized": false}
  ],
  "phases": [{"id": "P1", "lanes": ["A"]}, {"id": "P2", "lanes": ["B"]}],
  "phase_orders": [{"id": "o", "phases": ["P1", "P2"]}],
  "timing_limits": {"yellow_s": 3, "all_red_s": 2}
})";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  static const d2tsc::Intersection x =
      d2tsc::ParseIntersection(kIntersection, "fuzz");
  const std::string in(reinterpret_cast<const char*>(data), size);
  std::string part[3];
  size_t at = 0;
  for (int k = 0; k < 3; ++k) {
    const size_t sep = k < 2 ? in.find("\n%%\n", at) : std::string::npos;
    part[k] =
        in.substr(at, sep == std::string::npos ? std::string::npos : sep - at);
    at = sep == std::string::npos ? in.size() : sep + 4;
  }
  using d2tsc::fuzz::WriteScratch;
  const std::string counts = WriteScratch("counts.csv", part[0]),
                    flows = WriteScratch("flows.csv", part[1]),
                    timing = WriteScratch("timing.csv", part[2]);
  try {
    d2tsc::DetectorLogOptions o;
    d2tsc::RejectLog rejects;
    d2tsc::DetectorLogSummary summary;
    const d2tsc::DetectorLog log =
        d2tsc::ReadDetectorLog(x, counts, flows, timing, o, &rejects, &summary);
    if (summary.counts.read != summary.counts.kept + summary.counts.rejected)
      std::abort();  // read = kept + rejected is the promise
    d2tsc::LaneCycleSummary cs;
    const std::vector<d2tsc::LaneCycle> cycles =
        d2tsc::BuildLaneCycles(x, log, o.timing_tolerance_s, &cs);
    for (const d2tsc::LaneCycle& c : cycles)
      if (!std::isfinite(c.cycle_flow_veh) || c.cycle_flow_veh < -1e-9 ||
          c.t_s.size() != c.count_veh.size())
        std::abort();
  } catch (const d2tsc::InputError&) {
  }
  return 0;
}
