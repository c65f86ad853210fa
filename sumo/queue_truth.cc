#include "sumo/queue_truth.h"

#include <algorithm>

#include "estimation/io/input_error.h"

namespace d2tsc {

void QueueTruthOptions::Validate() const {
  if (!(halt_speed_m_s > 0))
    throw OptionError("halt_speed_m_s", "must be positive");
  if (!(release_speed_m_s >= halt_speed_m_s))
    throw OptionError("release_speed_m_s", "must be >= halt_speed_m_s");
  if (!(max_gap_m >= 0)) throw OptionError("max_gap_m", "must be >= 0");
}

LaneQueue MeasureLaneQueue(int lane, std::vector<LaneVehicle>* vehicles,
                           const QueueTruthOptions& o) {
  std::sort(vehicles->begin(), vehicles->end(),
            [](const LaneVehicle& a, const LaneVehicle& b) {
              return a.front_m < b.front_m;
            });
  LaneQueue q;
  double chain_rear_m = 0.0;  // the stop line, then the last member's rear
  for (LaneVehicle& v : *vehicles) {
    VehicleQueueState& s = *v.state;
    if (v.speed_m_s < o.halt_speed_m_s) {
      s.halted = true;
      q.farthest_halted_m =
          std::max(q.farthest_halted_m, v.front_m + v.length_m);
    } else {
      s.moved = true;
    }
    if (v.speed_m_s > o.release_speed_m_s) s.halted = false;
    const bool was_member = s.member_of == lane;
    s.member_of = -1;
    // Excluded vehicles neither join nor break the chain.
    if (!s.halted || !s.moved || v.at_scheduled_stop) continue;
    if (!was_member && v.front_m - chain_rear_m > o.max_gap_m) continue;
    s.member_of = lane;
    chain_rear_m = std::max(chain_rear_m, v.front_m + v.length_m);
    q.length_m = chain_rear_m;
    ++q.vehicles;
  }
  return q;
}

}  // namespace d2tsc
