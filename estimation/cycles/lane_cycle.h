// LaneCycle: one lane's signal cycle, the unit the queuing model is fitted to
// (DESIGN.md §3-5). A lane's cycle runs from the start of its effective red
// (the end of its green; yellow and all-red count as red) to the start of its
// next red: red T_r, then green T_g. A lane green in two phases of a cycle
// with a clearance between them has two lane-cycles per controller cycle;
// greens of consecutive phases with no clearance between them are one. It
// carries the 5-s counts observed during
// the cycle and the cycle flow x^{f,c}, split from the interval flows.
#ifndef D2TSC_ESTIMATION_CYCLES_LANE_CYCLE_H_
#define D2TSC_ESTIMATION_CYCLES_LANE_CYCLE_H_

#include <string>
#include <vector>

#include "estimation/io/detector_log.h"
#include "estimation/io/intersection.h"

namespace d2tsc {

struct LaneCycle {
  int lane = 0;          // index into Intersection::lanes
  int cycle_index = 0;   // index into DetectorLog::cycles of the green's start
  double start_s = 0.0;  // absolute start of the lane's red
  double red_s = 0.0;    // T_r
  double green_s = 0.0;  // T_g
  double prev_green_s = 0.0;  // the lane's green just before start_s
  int phase_order = 0;        // order of the controller cycle holding the green
  std::vector<double> t_s;    // sample times relative to start_s
  std::vector<double> count_veh;  // x^n at those times
  double cycle_flow_veh = 0.0;    // x^{f,c}: vehicles leaving in the cycle
  // Start of the flow interval holding the cycle's midpoint: the reward
  // interval this lane-cycle counts towards.
  double interval_start_s = 0.0;
  // That interval is one the lane's flows record (false for a cycle that
  // runs past the end of the data: its interval has no flow row).
  bool interval_recorded = false;
  bool flow_complete = false;  // every second of the cycle has a kept flow
  bool count_gap = false;      // a gap in the counts falls inside the cycle
  bool flow_split_fallback = false;  // an interval fell back to time shares

  double cycle_s() const { return red_s + green_s; }
  double end_s() const { return start_s + red_s + green_s; }
};

// How one lane's interval flow was apportioned (kept for audit and tests).
struct IntervalSplit {
  int lane = 0;
  double interval_start_s = 0.0;
  double flow_veh = 0.0;          // x^f of the interval as read
  double to_cycles_veh = 0.0;     // apportioned to lane-cycles
  double to_uncovered_veh = 0.0;  // apportioned to time outside lane-cycles
  double zeta = 0.0;              // normalised arrival rate (paper's zeta)
  bool fallback = false;          // split by time share instead of zeta
};

struct LaneCycleSummary {
  int lane_cycles = 0;         // lane-cycles built (signalized lanes)
  int timing_breaks = 0;       // lane-cycles not built: timing discontinuous
  int incomplete_flow = 0;     // lane-cycles missing part of their flow
  int fallback_intervals = 0;  // interval splits that fell back to time
  std::vector<IntervalSplit> splits;
};

// How an interval's flow is shared by the lane-cycles it overlaps.
enum class FlowSplit {
  kTimeShare,   // by the share of each cycle's duration inside the interval
  kGreenShare,  // by the share of its green, where a stop line discharges
};

// Builds the lane-cycles of every signalized lane and splits each interval
// flow over the cycles it overlaps (DESIGN.md §5). The split of interval k
// over segment c (a lane-cycle, or time no lane-cycle covers) is
//   part_{c,k} = f_{c,k} (x^n(s_c) - x^n(e_c) + zeta_k m_c T_c),
// with f_{c,k} the share of c's duration inside k (FlowSplit::kTimeShare,
// the paper's reading and the default) or of its green inside k
// (kGreenShare: a stop-line detector counts the cycle's departures in its
// green; uncovered time keeps its time share), m_c the largest count in c
// and zeta_k solved so that the parts add up to the interval flow. When
// zeta_k would be negative or a part negative, interval k falls back to
// shares of the same time (with kGreenShare, by duration where k holds no
// green). The cycle flow is the sum of its parts, so cycle flows add back
// to interval flows exactly.
std::vector<LaneCycle> BuildLaneCycles(const Intersection& intersection,
                                       const DetectorLog& log,
                                       double timing_tolerance_s,
                                       LaneCycleSummary* summary,
                                       FlowSplit split = FlowSplit::kTimeShare);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_CYCLES_LANE_CYCLE_H_
