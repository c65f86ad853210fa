// IncomingLanes: what the closed loop and the junction recorder read from a
// junction's incoming lanes every second, and write from it: the 5-s
// counts, each signalized lane's open lane-cycle of ground truth, the
// vehicles that left a lane (crossed its stop line: served), and per flow
// interval the flows and the interval truth. The two differ only in who
// drives the signal and where a lane's red starts.
#ifndef D2TSC_SUMO_INCOMING_LANES_H_
#define D2TSC_SUMO_INCOMING_LANES_H_

#include <ostream>
#include <string>
#include <unordered_map>
#include <vector>

#include "estimation/io/intersection.h"
#include "estimation/io/output_file.h"
#include "sumo/lane_cycle_truth.h"
#include "sumo/lane_observer.h"
#include "sumo/queue_truth.h"
#include "sumo/scenario.h"

namespace d2tsc {

// The five files a recording writes, each whole or not at all (a killed
// simulation leaves .partial names): the data infer reads and the truth.
struct RecordingFiles {
  explicit RecordingFiles(const std::string& out_dir);
  OutputFile counts, flows, timing, truth, truth_intervals;
  void Commit();
};

// One flow interval as the incoming lanes saw it, for a controller.
struct IncomingInterval {
  std::vector<double> flow_veh;        // crossings per lane
  std::vector<double> mean_count_veh;  // mean 5-s count per lane
  std::vector<double> max_count_veh;   // largest 5-s count per lane
  double sum_max_queue_m = 0.0;        // over signalized lanes
};

class IncomingLanes {
 public:
  // `lanes[l]` is the SUMO lane of intersection lane l, counted within
  // `detection_range_m[l]` of its stop line. Reads the lanes from libsumo.
  IncomingLanes(const Intersection& intersection,
                const std::vector<SumoLane>& lanes,
                const std::vector<double>& detection_range_m,
                const QueueTruthOptions& truth);

  // After the step to `now`: reads every lane, writes its 5-s count row to
  // `counts` when `sample`, adds the second to each signalized lane's open
  // lane-cycle (in its green when `in_green[l]`), and counts the vehicles
  // gone from the lanes as served.
  void Observe(double now, bool sample, const std::vector<bool>& in_green,
               std::ostream& counts);

  // Lane l's red starts at `start_s`: writes its open lane-cycle (red
  // `red_s`, green up to start_s) to `truth` when one is open, and opens
  // the next. Returns whether a row was written.
  bool StartLaneCycle(int l, double start_s, double red_s, std::ostream& truth);
  // Start of lane l's open lane-cycle (< 0: none yet).
  double open_start_s(int l) const { return open_[l].start_s; }

  // Ends the flow interval starting at `start_s`: writes its flows and
  // interval truth when `write`, and starts the next.
  IncomingInterval EndInterval(double start_s, bool write, std::ostream& flows,
                               std::ostream& truth_int);

  long crossed() const { return crossed_; }
  double total_delay_veh_s() const { return total_delay_veh_s_; }
  long vehicles_on_lanes() const { return static_cast<long>(vehicles_.size()); }

 private:
  const Intersection& x_;
  QueueTruthOptions truth_;
  std::vector<LaneObserver> observers_;
  std::vector<std::string> approach_edge_;
  std::vector<LaneCycleTruth> open_;
  std::vector<LaneSecond> now_;
  // The vehicles on the incoming lanes (each knows its lane), and the
  // number of the last observation.
  ObservedVehicles vehicles_;
  long step_ = 0;
  PendingInsertions pending_;
  std::vector<double> flow_, count_sum_, count_max_, queue_;
  int samples_ = 0;
  double delay_ = 0.0, served_ = 0.0;
  long crossed_ = 0;
  double total_delay_veh_s_ = 0.0;
};

}  // namespace d2tsc

#endif  // D2TSC_SUMO_INCOMING_LANES_H_
