// DetectorLog: the validated coarse detector data of one intersection, the
// first typed stage of the pipeline (DESIGN.md §2): per-lane 5-s vehicle
// counts in the detection range, per-lane stop-line flows per interval, and
// the signal timing of every cycle as run. Rows that fail validation go to a
// RejectLog with a reason; structural problems throw InputError.
#ifndef D2TSC_ESTIMATION_IO_DETECTOR_LOG_H_
#define D2TSC_ESTIMATION_IO_DETECTOR_LOG_H_

#include <string>
#include <vector>

#include "estimation/io/intersection.h"
#include "estimation/io/reject_log.h"

namespace d2tsc {

// The timing of one controller cycle. The cycle starts with the green of the
// first phase of its order; each phase p runs green_s[p], then its yellow,
// then its all-red: yellow_s and all_red_s for every phase, or per phase
// when the by-position vectors are given (timing.csv's per-phase form). A
// phase with a green of 0 was skipped (an actuated controller with no call
// on it): it shows neither green nor clearance, so its lanes stay red.
struct CycleTiming {
  double start_s = 0.0;
  double cycle_s = 0.0;
  int phase_order = 0;          // index into Intersection::phase_orders
  std::vector<double> green_s;  // by position in the order
  double yellow_s = 0.0;        // of every phase, unless per phase below
  double all_red_s = 0.0;
  // By position in the order; empty: yellow_s and all_red_s for each.
  std::vector<double> phase_yellow_s, phase_all_red_s;
  int line = 0;  // line in timing.csv

  double end_s() const { return start_s + cycle_s; }
  bool Skipped(int position) const { return green_s[position] == 0.0; }
  // A skipped phase's clearance is 0 (the per-phase form must say so).
  double Yellow(int position) const {
    if (Skipped(position)) return 0.0;
    return phase_yellow_s.empty() ? yellow_s : phase_yellow_s[position];
  }
  double AllRed(int position) const {
    if (Skipped(position)) return 0.0;
    return phase_all_red_s.empty() ? all_red_s : phase_all_red_s[position];
  }
  // Start of the green of the phase at `position`, absolute time in s.
  double GreenStart(int position) const;
};

struct CountSeries {
  std::vector<double> time_s;
  std::vector<double> count_veh;
};

struct FlowInterval {
  double start_s = 0.0;
  double flow_veh = 0.0;
};

struct DetectorLog {
  std::vector<CountSeries> counts;               // per lane, sorted by time
  std::vector<std::vector<FlowInterval>> flows;  // per lane, sorted
  std::vector<CycleTiming> cycles;               // sorted, non-overlapping
};

struct DetectorLogOptions {
  // Counts above count_capacity_factor * N_cap (N_cap = L_dr k_j) are
  // physically impossible for the range and are rejected. Above 1 to allow a
  // vehicle straddling the range edge and short vehicles.
  double count_capacity_factor = 1.1;
  // Stop-line flows above this rate (veh/s per lane, 1.0 = 3600 veh/h) over an
  // interval are rejected.
  double max_flow_veh_per_s = 1.0;
  // Tolerance, in s, for greens + yellows + all-reds to add up to the cycle
  // and for cycle-to-cycle continuity.
  double timing_tolerance_s = 0.5;
  // A step between kept count samples above gap_factor * count_interval_s is
  // recorded as a gap.
  double gap_factor = 1.5;
  // A file with a larger share of its rows rejected stops the run
  // (estimation/io/export_checks.h): most rows rejected is an export
  // mistake, not noise.
  double max_rejected_share = 0.5;
  // Run the export checks (estimation/io/export_checks.h) after reading.
  bool check_export = true;

  // Throws OptionError naming the first invalid field.
  void Validate() const;
};

// What one file contributed: read = kept + rejected.
struct FileReadSummary {
  std::string file;
  int read = 0;
  int kept = 0;
  int rejected = 0;
};

struct DetectorLogSummary {
  FileReadSummary counts, flows, timing;
  int gaps = 0;
  std::string ToString() const;
};

// Reads the three CSVs:
//   counts: time_s,lane,count_veh
//   flows:  interval_start_s,lane,flow_veh
//   timing: cycle_start_s,cycle_s,phase_order,green_1_s..green_P_s,yellow_s,
//           all_red_s   (greens by position in the cycle's phase order; a
//           green of 0 is a skipped phase, at least one phase served)
DetectorLog ReadDetectorLog(const Intersection& intersection,
                            const std::string& counts_path,
                            const std::string& flows_path,
                            const std::string& timing_path,
                            const DetectorLogOptions& options,
                            RejectLog* rejects, DetectorLogSummary* summary);

// Header of timing.csv for an intersection with `phases` phases per cycle.
// timing.csv's header: one yellow_s and all_red_s for every phase, or, with
// `per_phase_clearance`, yellow_<p>_s and all_red_<p>_s for each.
std::vector<std::string> TimingHeader(int phases,
                                      bool per_phase_clearance = false);
// Headers of counts.csv and flows.csv.
std::vector<std::string> CountsHeader();
std::vector<std::string> FlowsHeader();

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_IO_DETECTOR_LOG_H_
