// NetIntersection: intersection.json for one traffic light of a user's own
// SUMO network, read through libsumo from the net and its signal program:
// the incoming lanes with approach (the compass side traffic comes from)
// and movement (from the lanes' links), the phases from the program's green
// states in their order (a lane green at the start of two phases belongs
// to both), each phase's yellow and all-red from its clearance phases, the
// detection range capped at each lane's length, the storage (the lane's
// length to its upstream junction) and FD defaults from the lane's speed.
// What the format cannot describe is said, lane by lane, not guessed: a
// lane never green, or red only in a clearance; lanes of one phase whose
// greens end at different times (approximated, said).
#ifndef D2TSC_SUMO_NET_INTERSECTION_H_
#define D2TSC_SUMO_NET_INTERSECTION_H_

#include <string>
#include <vector>

#include "estimation/io/intersection.h"
#include "sumo/scenario.h"

namespace d2tsc {

// SUMO signal-state characters: green (G priority, g permissive), yellow,
// red (r, s stop-then-go, u red-yellow).
inline bool IsGreenSignal(char c) { return c == 'G' || c == 'g'; }
inline bool IsYellowSignal(char c) { return c == 'y' || c == 'Y'; }
inline bool IsRedSignal(char c) { return c == 'r' || c == 's' || c == 'u'; }

struct NetIntersectionOptions {
  std::string net_path;  // the SUMO network (.net.xml)
  std::string tls_id;    // the traffic light to describe
  // The signal program to read; empty: the one the net starts with.
  std::string program_id;
  // Camera range, m; a lane shorter than this gets its own length.
  double detection_range_m = 150.0;
  // Jam spacing, m/veh: SUMO's default vehicle type (5 m long, 2.5 m
  // minGap); the net does not carry the vehicle types of the routes.
  double jam_spacing_m = 7.5;
  // Speed of the starting wave, m/s: t^S = range / this.
  double starting_wave_speed_m_s = 6.0;
  void Validate() const;  // throws OptionError naming the field
};

struct NetIntersectionSummary {
  // Lanes into the junction: with a link the traffic light controls, or
  // through the junction without one (a free right turn, unsignalized).
  int incoming_lanes = 0;
  int described = 0;   // of which in intersection.json
  int signalized = 0;  // of the described, with a red in the cycle
  int green_phases = 0;
  double cycle_s = 0.0;  // the program's cycle length
  // What could not be described or was approximated, one line each.
  std::vector<std::string> problems;
  std::string ToString() const;
};

struct NetIntersection {
  Intersection intersection;  // passes ReadIntersection's checks
  ScenarioLayout layout;      // estimator lane id <-> SUMO lane
  NetIntersectionSummary summary;
  std::string program_id;  // the signal program described
  // Per phase of that program, the index in intersection.phases of the
  // phase it belongs to (its green or the clearance after it).
  std::vector<int> program_phase;
};

// Starts and closes a libsumo simulation of the net (one per process at a
// time). Throws InputError naming the net for a missing traffic light or
// program, and when no lane can be described.
NetIntersection DescribeTrafficLight(const NetIntersectionOptions& options);
// Every traffic light of the net (options.tls_id is ignored): each one's
// description, or the reason it has none.
struct NetTrafficLight {
  std::string tls_id;
  bool described = false;
  NetIntersection result;  // when described
  std::string error;       // when not: what could not be described
};
std::vector<NetTrafficLight> DescribeEveryTrafficLight(
    const NetIntersectionOptions& options);

// The same inside a simulation already running (options.net_path is only
// named in errors).
NetIntersection DescribeRunningTrafficLight(
    const NetIntersectionOptions& options);

}  // namespace d2tsc

#endif  // D2TSC_SUMO_NET_INTERSECTION_H_
