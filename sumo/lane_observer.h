// LaneObserver: what the simulator shows of one incoming lane after each
// simulated second, read through libsumo: the camera's count in the
// detection range, the second's time loss, and the ground-truth queue
// (sumo/queue_truth.h). The closed loop and the hand-built SUMO tests share
// it, so the truth a test checks is the truth the accuracy tables use.
#ifndef D2TSC_SUMO_LANE_OBSERVER_H_
#define D2TSC_SUMO_LANE_OBSERVER_H_

#include <string>
#include <unordered_map>
#include <vector>

#include "sumo/queue_truth.h"

namespace d2tsc {

// What is kept of one vehicle while it is on the incoming lanes.
struct ObservedVehicle {
  double speed_factor = 1.0;    // read once
  double length_m = 5.0;        // read once
  double max_speed_m_s = 50.0;  // read once (its type's)
  VehicleQueueState queue;      // the queue tracker's state
  // Time loss on the incoming lanes so far, s: sum of (1 - v / v_free) dt.
  double time_loss_s = 0.0;
  int lane = -1;        // the lane it was last seen on (intersection index)
  long seen_step = -1;  // the observation that last saw it
};
using ObservedVehicles = std::unordered_map<std::string, ObservedVehicle>;

// One lane at one second.
struct LaneSecond {
  double count_in_range = 0.0;  // vehicles whose front is within the range
  double delay_veh_s = 0.0;     // the second's time loss over the lane
  LaneQueue queue;
  int vehicles = 0;  // on the lane
};

class LaneObserver {
 public:
  // `index`: the lane's index in the intersection (the queue tracker's lane
  // identity); reads the lane's length and speed limit from libsumo.
  LaneObserver(int index, std::string sumo_lane, double detection_range_m);

  // Reads the lane after a step. Adds each vehicle seen to `vehicles` (first
  // sight reads its constants) and marks it seen on this lane at `step`.
  LaneSecond Observe(const QueueTruthOptions& options,
                     ObservedVehicles* vehicles, long step);

  double length_m() const { return length_m_; }
  const std::string& sumo_lane() const { return sumo_lane_; }

 private:
  int index_;
  std::string sumo_lane_;
  double detection_range_m_;
  double length_m_;
  double speed_limit_m_s_;
  std::vector<LaneVehicle> scratch_;
};

// Vehicles SUMO holds back for insertion (their departure is due but the
// start of their route is full), per first edge of their route.
class PendingInsertions {
 public:
  // Counts the pending vehicles now.
  void Update();
  int OnEdge(const std::string& edge) const;

 private:
  std::unordered_map<std::string, std::string> first_edge_;  // by vehicle
  std::unordered_map<std::string, int> count_;
};

}  // namespace d2tsc

#endif  // D2TSC_SUMO_LANE_OBSERVER_H_
