// The ground-truth queue on a hand-built SUMO case (plain XML through
// netconvert, run through libsumo with the closed loop's LaneObserver): a
// long contiguous queue counts to its tail; a vehicle halted far upstream at
// a scheduled stop and a vehicle inserted at speed 0 far upstream do not,
// while the old "farthest halted vehicle" definition reads both.
#include <gtest/gtest.h>
#include <libsumo/libsumo.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "sumo/lane_cycle_truth.h"
#include "sumo/lane_observer.h"

namespace d2tsc {
namespace {

namespace fs = std::filesystem;

void Write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

// One 500 m single-lane approach to a signal held red for the first 200 s.
// q0..q29 arrive every 3 s from t = 0 and queue at the stop line (7.5 m per
// vehicle: about 225 m); "parked" departs at 100 s and halts 40 s at a
// scheduled stop 25 m into the lane (475 m from the stop line); "inserted"
// enters at 150 s at speed 0, 30 m into the lane (470 m out), then drives
// up to the tail of the queue and joins it. After the queue has gone,
// "near_inserted" enters at 280 s at speed 0 10 m before the stop line, and
// "near_parked" halts 20 s at a scheduled stop 15 m before it: within the
// chain's reach of the stop line, neither is a queue.
fs::path BuildCase() {
  const fs::path dir = fs::temp_directory_path() /
                       ("d2tsc_truth_case_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Write(dir / "case.nod.xml",
        "<nodes>\n"
        "  <node id=\"A\" x=\"0\" y=\"0\"/>\n"
        "  <node id=\"C\" x=\"500\" y=\"0\" type=\"traffic_light\"/>\n"
        "  <node id=\"B\" x=\"700\" y=\"0\"/>\n"
        "</nodes>\n");
  Write(dir / "case.edg.xml",
        "<edges>\n"
        "  <edge id=\"in\" from=\"A\" to=\"C\" numLanes=\"1\" speed=\"13.89\" "
        "length=\"500\"/>\n"
        "  <edge id=\"out\" from=\"C\" to=\"B\" numLanes=\"1\" "
        "speed=\"13.89\"/>\n"
        "</edges>\n");
  const std::string cmd =
      "netconvert --node-files " + (dir / "case.nod.xml").string() +
      " --edge-files " + (dir / "case.edg.xml").string() + " -o " +
      (dir / "case.net.xml").string() + " --no-turnarounds true > " +
      (dir / "netconvert.log").string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "netconvert: see " << dir;
  std::ostringstream r;
  r << "<routes>\n"
       "  <vType id=\"car\" length=\"5\" minGap=\"2.5\" sigma=\"0\"/>\n"
       "  <route id=\"r\" edges=\"in out\"/>\n";
  for (int i = 0; i < 30; ++i)
    r << "  <vehicle id=\"q" << i << "\" type=\"car\" route=\"r\" depart=\""
      << 3 * i << "\" departSpeed=\"max\"/>\n";
  r << "  <vehicle id=\"parked\" type=\"car\" route=\"r\" depart=\"100\" "
       "departSpeed=\"max\">\n"
       "    <stop lane=\"in_0\" endPos=\"25\" duration=\"40\"/>\n"
       "  </vehicle>\n"
       "  <vehicle id=\"inserted\" type=\"car\" route=\"r\" depart=\"150\" "
       "departPos=\"30\" departSpeed=\"0\"/>\n"
       "  <vehicle id=\"near_parked\" type=\"car\" route=\"r\" depart=\"270\" "
       "departSpeed=\"max\">\n"
       "    <stop lane=\"in_0\" endPos=\"485\" duration=\"20\"/>\n"
       "  </vehicle>\n"
       "  <vehicle id=\"near_inserted\" type=\"car\" route=\"r\" "
       "depart=\"280\" departPos=\"490\" departSpeed=\"0\"/>\n"
       "</routes>\n";
  Write(dir / "case.rou.xml", r.str());
  return dir;
}

TEST(QueueTruthSumoTest, ContiguousQueueCountsAndVehiclesFarUpstreamDoNot) {
  const fs::path dir = BuildCase();
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  libsumo::Simulation::start(
      {"sumo", "-n", (dir / "case.net.xml").string(), "-r",
       (dir / "case.rou.xml").string(), "--step-length", "1", "--no-step-log",
       "true", "--no-warnings", "true", "--time-to-teleport", "-1"});
  const std::string tls = libsumo::TrafficLight::getIDList().at(0);
  const std::string red(
      libsumo::TrafficLight::getRedYellowGreenState(tls).size(), 'r');
  const std::string green(red.size(), 'G');
  QueueTruthOptions options;
  LaneObserver lane(0, "in_0", 150.0);
  ObservedVehicles vehicles;
  std::map<int, LaneSecond> at;  // by time after the step
  for (int t = 0; t < 340; ++t) {
    libsumo::TrafficLight::setRedYellowGreenState(tls, t < 200 ? red : green);
    libsumo::Simulation::step();
    at[t + 1] = lane.Observe(options, &vehicles, t);
  }
  libsumo::Simulation::close();

  // By 140 s all 30 have stopped behind each other: 30 x 5 m + 29 x 2.5 m
  // of gaps = 222.5 m from the first front, which stops just behind the
  // stop line.
  const LaneSecond& full = at[140];
  EXPECT_EQ(full.queue.vehicles, 30);
  EXPECT_GT(full.queue.length_m, 222.0);
  EXPECT_LT(full.queue.length_m, 228.0);
  // The parked vehicle, halted 475-480 m out from about 102 s to 140 s, is
  // in the old definition only.
  EXPECT_GT(full.queue.farthest_halted_m, 470.0);
  // The inserted vehicle, at speed 0 470-475 m out in its first second, is
  // in the old definition only; the queue is still the 30.
  const LaneSecond& inserted = at[151];
  EXPECT_EQ(inserted.queue.vehicles, 30);
  EXPECT_LT(inserted.queue.length_m, 228.0);
  EXPECT_GT(inserted.queue.farthest_halted_m, 465.0);
  // Both then drive to the tail and join it: 32 vehicles.
  const LaneSecond& joined = at[199];
  EXPECT_EQ(joined.queue.vehicles, 32);
  EXPECT_NEAR(joined.queue.length_m, full.queue.length_m + 15.0, 1.0);
  EXPECT_DOUBLE_EQ(joined.queue.farthest_halted_m, joined.queue.length_m);
  // In range: the 150 m camera sees 20 of the 32 (fronts within 150 m).
  EXPECT_EQ(joined.count_in_range, 20.0);
  // Green at 200 s: the discharge has started, the standing tail is still
  // the queue, and by 260 s it is gone.
  EXPECT_GT(at[205].queue.length_m, 200.0);
  EXPECT_EQ(at[260].queue.vehicles, 0);
  // Inserted at speed 0 near the stop line, it has not moved yet.
  EXPECT_EQ(at[281].queue.vehicles, 0);
  EXPECT_GT(at[281].queue.farthest_halted_m, 5.0);
  // Halted at its stop near the stop line.
  int parked_seconds = 0;
  for (int t = 290; t <= 340; ++t) {
    if (at[t].queue.farthest_halted_m > 15.0) {
      ++parked_seconds;
      EXPECT_EQ(at[t].queue.vehicles, 0) << "at " << t << " s";
    }
  }
  EXPECT_GE(parked_seconds, 15);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace d2tsc
