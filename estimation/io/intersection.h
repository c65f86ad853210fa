// Intersection: the static description of one signalized intersection read
// from intersection.json: its entrance lanes (with detection range and
// fundamental-diagram defaults), its signal phases, the phase orders that
// sequence them (the paper's Phi_M), and the timing limits.
#ifndef D2TSC_ESTIMATION_IO_INTERSECTION_H_
#define D2TSC_ESTIMATION_IO_INTERSECTION_H_

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace d2tsc {

// Triangular fundamental diagram of one lane, q = min(u k, w (k_j - k)).
struct FundamentalDiagram {
  // Jam spacing 1/k_j in metres per vehicle (paper: 7.5).
  double jam_spacing_m = 7.5;
  // t^S: time the starting wave needs to cross the detection range, in s
  // (paper: 25). The starting-wave speed is w = L_dr / t^S.
  double starting_wave_time_s = 25.0;
  // Free-flow speed u in m/s.
  double free_speed_m_s = 13.9;

  double jam_density_veh_m() const { return 1.0 / jam_spacing_m; }
};

struct Lane {
  std::string id;
  std::string approach;  // e.g. "N", "E", "S", "W"
  // "left", "through", "right" or a shared lane's "through_right",
  // "left_through", "left_right", "left_through_right".
  std::string movement;
  // False for free right turns: excluded from queue, delay and reward.
  bool signalized = true;
  double detection_range_m = 150.0;  // L_dr
  // The longest queue the lane can hold, m: its length to the upstream
  // junction or, in a simulation, to where vehicles enter. Infinite when
  // not given ("storage_m" in intersection.json is optional).
  double storage_m = INFINITY;
  FundamentalDiagram fd;

  // N_cap = L_dr k_j: the most vehicles the detection range can hold.
  double capacity_veh() const {
    return detection_range_m * fd.jam_density_veh_m();
  }
};

struct TimingLimits;

struct Phase {
  std::string id;
  std::vector<int> lanes;  // indices into Intersection::lanes, green lanes
  // Yellow and all-red after this phase's green, s: "yellow_s" and
  // "all_red_s" of the phase in intersection.json, else the timing limits'.
  // NaN only before ParseIntersection resolves them.
  double yellow_s = NAN;
  double all_red_s = NAN;
  double clearance_s(const TimingLimits& limits) const;
};

struct PhaseOrder {
  std::string id;
  std::vector<int> phases;  // indices into Intersection::phases, in sequence
};

struct TimingLimits {
  double min_green_s = 10.0;
  double min_cycle_s = 60.0;
  double max_cycle_s = 180.0;
  double yellow_s = 3.0;   // default yellow after each phase
  double all_red_s = 2.0;  // default all-red after each phase
};

inline double Phase::clearance_s(const TimingLimits& limits) const {
  return (std::isnan(yellow_s) ? limits.yellow_s : yellow_s) +
         (std::isnan(all_red_s) ? limits.all_red_s : all_red_s);
}

struct Intersection {
  std::string name;
  double count_interval_s = 5.0;   // sampling period of the 5-s counts
  double flow_interval_s = 300.0;  // length of one flow interval
  std::vector<Lane> lanes;
  std::vector<Phase> phases;
  std::vector<PhaseOrder> phase_orders;
  TimingLimits limits;

  std::optional<int> LaneIndex(const std::string& id) const;
  std::optional<int> PhaseOrderIndex(const std::string& id) const;
  // Position (0-based) in `order` of the first phase that serves `lane`;
  // nullopt for a lane not served by the order (unsignalized lanes).
  std::optional<int> GreenPosition(int order, int lane) const;
  // Every position in `order` whose phase serves `lane`, ascending: a lane
  // may be green in several phases of a cycle (an overlap, a left turn
  // served twice). Greens of consecutive phases with no clearance between
  // them are one green (BuildLaneCycles).
  std::vector<int> GreenPositions(int order, int lane) const;
  // Number of phases per cycle (every order has the same count).
  int phases_per_cycle() const;
  // Yellow and all-red of every phase in a cycle of `order`, s.
  double lost_time_s(int order = 0) const;
  // Every phase has the timing limits' yellow and all-red.
  bool uniform_clearance() const;
};

// Reads and checks intersection.json. Throws InputError naming the file, the
// JSON pointer of the bad field and its value.
Intersection ReadIntersection(const std::string& path);
// Same, from JSON text; `source` names it in errors.
Intersection ParseIntersection(const std::string& json_text,
                               const std::string& source);
// Serialises to the same schema ReadIntersection accepts.
std::string IntersectionToJson(const Intersection& intersection);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_IO_INTERSECTION_H_
