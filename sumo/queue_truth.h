// QueueTruth: the ground-truth queue of one lane, measured from the vehicle
// states of each simulation second (DESIGN.md §12, §15). Every accuracy
// number of the toolkit rests on this definition, so it is kept apart from
// the closed loop and tested on hand-made lanes.
//
// The definition (the queue-counter convention traffic engineers know from
// microsimulators, with the paper's 5.4 km/h threshold):
//  - A vehicle enters the queue state when its speed drops below
//    `halt_speed_m_s` and leaves it only when it exceeds `release_speed_m_s`
//    (hysteresis): a vehicle creeping up in a queue stays queued.
//  - The lane's queue is a chain from the stop line: the first member is a
//    vehicle in the queue state whose front is within `max_gap_m` of the stop
//    line; each further member is a vehicle in the queue state whose front is
//    within `max_gap_m` of the rear of the member ahead of it. Vehicles that
//    are moving neither join nor break the chain.
//  - A member stays a member while it keeps the queue state on this lane,
//    even when the vehicles ahead of it have started: during the discharge the
//    queue is the stopped tail that the starting wave has not reached yet, and
//    the queue ends when its last member moves off.
//  - Queue length = distance from the stop line to the rear of the farthest
//    member. A vehicle stopped far from any queue (one waiting to change
//    lanes in an empty stretch) is not a queue.
//  - Excluded, neither joining nor breaking the chain: a vehicle that has
//    not moved since SUMO inserted it (inserted at speed 0, it would start a
//    "queue" wherever the insertion happens) and a vehicle halted at a
//    scheduled stop (parked, a bus at its stop). Teleporting vehicles are on
//    no lane; only vehicles on the lane itself (its approach from the
//    upstream node) are seen.
//  - The old definition, the rear of the farthest vehicle below
//    `halt_speed_m_s` anywhere on the lane, is kept as `farthest_halted_m`
//    so the difference stays visible.
#ifndef D2TSC_SUMO_QUEUE_TRUTH_H_
#define D2TSC_SUMO_QUEUE_TRUTH_H_

#include <vector>

namespace d2tsc {

struct QueueTruthOptions {
  // Entering the queue state: speed below this, m/s (5.4 km/h, the paper's
  // stopped threshold).
  double halt_speed_m_s = 1.5;
  // Leaving it: speed above this, m/s (10.8 km/h; microsimulators' queue
  // counters use 10 km/h).
  double release_speed_m_s = 3.0;
  // Largest net gap (front of a vehicle to the rear of the member ahead, or
  // to the stop line) that still chains a vehicle into the queue, m
  // (queue counters use 10-20 m).
  double max_gap_m = 20.0;
  void Validate() const;  // throws OptionError naming the field
};

// What the tracker keeps of one vehicle between seconds.
struct VehicleQueueState {
  bool halted = false;  // in the queue state (hysteresis)
  bool moved = false;   // has been faster than halt_speed_m_s since insertion
  int member_of = -1;   // lane whose queue it was a member of, -1 = none
};

// One vehicle on the lane at this second.
struct LaneVehicle {
  double front_m = 0.0;  // distance from the stop line to its front, m
  double length_m = 5.0;
  double speed_m_s = 0.0;
  VehicleQueueState* state = nullptr;  // persists between seconds
  bool at_scheduled_stop = false;      // parked, or a bus at its stop
};

struct LaneQueue {
  double length_m = 0.0;  // stop line to the rear of the farthest member
  int vehicles = 0;       // members
  // The old, literal definition: the rear of the farthest vehicle below
  // halt_speed_m_s on the lane, excluded or not, chained or not, m.
  double farthest_halted_m = 0.0;
};

// Updates every vehicle's state and measures the queue of `lane`. Reorders
// `vehicles` by distance from the stop line.
LaneQueue MeasureLaneQueue(int lane, std::vector<LaneVehicle>* vehicles,
                           const QueueTruthOptions& options);

}  // namespace d2tsc

#endif  // D2TSC_SUMO_QUEUE_TRUTH_H_
