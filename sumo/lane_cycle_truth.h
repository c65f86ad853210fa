// LaneCycleTruth: the ground truth of one lane-cycle (the start of the
// lane's red to the start of its next red), accumulated second by second
// from LaneObserver, and truth_lane_cycles.csv, whose header defines every
// column (DESIGN.md §12).
#ifndef D2TSC_SUMO_LANE_CYCLE_TRUTH_H_
#define D2TSC_SUMO_LANE_CYCLE_TRUTH_H_

#include <ostream>
#include <string>

#include "sumo/lane_observer.h"
#include "sumo/queue_truth.h"

namespace d2tsc {

struct LaneCycleTruth {
  double start_s = -1.0;       // < 0: no lane-cycle open yet
  double start_queue_m = 0.0;  // queue at the lane-cycle's first second
  int start_vehicles = 0;      // vehicles on the lane then
  double max_queue_m = 0.0;
  double max_farthest_halted_m = 0.0;  // the old, literal definition
  double delay_veh_s = 0.0;
  int served = 0;
  double served_time_loss_s = 0.0;  // of the vehicles served
  bool cleared = false;      // the queue was empty at some second of the green
  bool at_lane_end = false;  // the queue reached the lane's upstream end
  int max_pending = 0;       // vehicles held back for insertion on the approach

  // Adds one second. `lane_length_m` and `max_gap_m` decide at_lane_end;
  // `in_green` whether an empty queue clears the lane-cycle.
  void AddSecond(const LaneSecond& s, int pending, bool in_green,
                 double lane_length_m, double max_gap_m);
  // A vehicle served from this lane, with its time loss on the approach.
  void AddServed(const ObservedVehicle& v);
};

// The comment lines and the header row. `provenance` is a comment line.
void WriteLaneCycleTruthHeader(std::ostream& out, const std::string& provenance,
                               const QueueTruthOptions& options);
void WriteLaneCycleTruthRow(std::ostream& out, const std::string& lane,
                            double red_s, double green_s,
                            const LaneCycleTruth& t);

}  // namespace d2tsc

#endif  // D2TSC_SUMO_LANE_CYCLE_TRUTH_H_
