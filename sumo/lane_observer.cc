#include "sumo/lane_observer.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <utility>

namespace d2tsc {

LaneObserver::LaneObserver(int index, std::string sumo_lane,
                           double detection_range_m)
    : index_(index),
      sumo_lane_(std::move(sumo_lane)),
      detection_range_m_(detection_range_m),
      length_m_(libsumo::Lane::getLength(sumo_lane_)),
      speed_limit_m_s_(libsumo::Lane::getMaxSpeed(sumo_lane_)) {}

LaneSecond LaneObserver::Observe(const QueueTruthOptions& o,
                                 ObservedVehicles* vehicles, long step) {
  LaneSecond s;
  scratch_.clear();
  // Two calls a second per vehicle (position, speed), one more for a halted
  // one (is it at a scheduled stop); the constants are read once. v_free =
  // min(lane limit x speed factor, the type's max speed) is SUMO's allowed
  // speed here. (A context subscription on the junction measured 1.7x
  // slower: its results are allocated per vehicle.)
  for (const std::string& id :
       libsumo::Lane::getLastStepVehicleIDs(sumo_lane_)) {
    const double pos = libsumo::Vehicle::getLanePosition(id);
    const double speed = libsumo::Vehicle::getSpeed(id);
    auto m = vehicles->find(id);
    if (m == vehicles->end()) {
      m = vehicles->emplace(id, ObservedVehicle{}).first;
      m->second.speed_factor = libsumo::Vehicle::getSpeedFactor(id);
      m->second.length_m = libsumo::Vehicle::getLength(id);
      m->second.max_speed_m_s = libsumo::Vehicle::getMaxSpeed(id);
    }
    ObservedVehicle& v = m->second;
    v.lane = index_;
    v.seen_step = step;
    if (pos >= length_m_ - detection_range_m_) s.count_in_range += 1;
    const bool at_stop = speed < o.halt_speed_m_s &&
                         (libsumo::Vehicle::getStopState(id) & 1) != 0;
    scratch_.push_back({length_m_ - pos, v.length_m, speed, &v.queue, at_stop});
    const double vfree =
        std::min(speed_limit_m_s_ * v.speed_factor, v.max_speed_m_s);
    if (vfree > 0) {
      const double loss = std::max(0.0, 1.0 - speed / vfree);
      s.delay_veh_s += loss;
      v.time_loss_s += loss;
    }
  }
  s.queue = MeasureLaneQueue(index_, &scratch_, o);
  s.vehicles = static_cast<int>(scratch_.size());
  return s;
}

void PendingInsertions::Update() {
  count_.clear();
  const std::vector<std::string> pending =
      libsumo::Simulation::getPendingVehicles();
  std::unordered_map<std::string, std::string> still;
  for (const std::string& id : pending) {
    auto it = first_edge_.find(id);
    std::string edge;
    if (it != first_edge_.end()) {
      edge = it->second;
    } else {
      const std::vector<std::string> route = libsumo::Vehicle::getRoute(id);
      if (!route.empty()) edge = route.front();
    }
    ++count_[edge];
    still.emplace(id, std::move(edge));
  }
  first_edge_ = std::move(still);
}

int PendingInsertions::OnEdge(const std::string& edge) const {
  auto it = count_.find(edge);
  return it == count_.end() ? 0 : it->second;
}

}  // namespace d2tsc
