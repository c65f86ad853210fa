// DescribeTrafficLight on networks built here with netgenerate and
// netconvert: a grid junction worked by hand, the toolkit's own scenario
// (whose intersection.json is known), and a program the format cannot fully
// describe. libsumo runs one simulation at a time: its own executable.
#include "sumo/net_intersection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "estimation/io/input_error.h"
#include "estimation/io/test_files.h"

namespace d2tsc {
namespace {

// A 3x3 grid of 2-lane streets, traffic lights everywhere; B1 is its
// centre, with its four arms `length` m long.
std::string Grid(const std::string& dir, double length) {
  const std::string net = dir + "/grid.net.xml";
  const std::string cmd =
      "netgenerate --grid --grid.number 3 --grid.length " +
      std::to_string(length) +
      " --default.lanenumber 2 --default-junction-type traffic_light "
      "--no-turnarounds true -o " +
      net + " > " + dir + "/netgenerate.log 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0)
      << testing::ReadFileText(dir + "/netgenerate.log");
  return net;
}

bool Mentions(const NetIntersectionSummary& s, const std::string& what) {
  return std::any_of(
      s.problems.begin(), s.problems.end(),
      [&](const std::string& p) { return p.find(what) != std::string::npos; });
}

TEST(NetIntersectionTest, GridJunctionByHand) {
  const std::string dir = testing::ScratchDir();
  NetIntersectionOptions o;
  o.net_path = Grid(dir, 200);
  o.tls_id = "B1";
  const NetIntersection n = DescribeTrafficLight(o);
  const Intersection& x = n.intersection;
  // netgenerate's program: N-S green 42 s, yellow 3 s, E-W green 42 s,
  // yellow 3 s; every incoming lane green in one of the two phases.
  EXPECT_EQ(n.summary.incoming_lanes, 8);
  EXPECT_EQ(n.summary.described, 8);
  EXPECT_EQ(n.summary.signalized, 8);
  EXPECT_DOUBLE_EQ(n.summary.cycle_s, 90);
  EXPECT_TRUE(n.summary.problems.empty()) << n.summary.ToString();
  ASSERT_EQ(x.phases.size(), 2u);
  EXPECT_DOUBLE_EQ(x.limits.yellow_s, 3);
  EXPECT_DOUBLE_EQ(x.limits.all_red_s, 0);
  // Arms from B2 (north of B1: y grows northwards) are the N approach; the
  // right lane of each arm carries through and right, the left lane left
  // and through.
  std::map<std::string, std::string> sumo_of;
  for (const SumoLane& l : n.layout.lanes) sumo_of[l.lane_id] = l.sumo_lane;
  EXPECT_EQ(sumo_of["N_TR"], "B2B1_0");
  EXPECT_EQ(sumo_of["N_LT"], "B2B1_1");
  EXPECT_EQ(sumo_of["E_TR"], "C1B1_0");
  EXPECT_EQ(sumo_of["W_LT"], "A1B1_1");
  for (const Lane& l : x.lanes) {
    EXPECT_DOUBLE_EQ(l.detection_range_m, 150);
    // The arm is 200 m between junction centres, less the junctions.
    EXPECT_GT(l.storage_m, 150);
    EXPECT_LT(l.storage_m, 200);
    EXPECT_NEAR(l.fd.free_speed_m_s, 13.89, 0.01);
    EXPECT_DOUBLE_EQ(l.fd.starting_wave_time_s, 25);
  }
  // N and S share a phase, E and W the other.
  const auto phase_of = [&](const std::string& id) {
    const int l = *x.LaneIndex(id);
    for (size_t p = 0; p < x.phases.size(); ++p)
      for (int m : x.phases[p].lanes)
        if (m == l) return static_cast<int>(p);
    return -1;
  };
  EXPECT_EQ(phase_of("N_TR"), phase_of("S_LT"));
  EXPECT_EQ(phase_of("E_TR"), phase_of("W_LT"));
  EXPECT_NE(phase_of("N_TR"), phase_of("E_TR"));
  // Another id is an error that lists the net's traffic lights.
  o.tls_id = "ZZ";
  try {
    DescribeTrafficLight(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("B1"), std::string::npos) << e.what();
  }
}

// The toolkit's own scenario, whose intersection.json is known: the same
// 17 lanes by approach, movement and signalization, the free right turn
// (no link of the light) among them as unsignalized.
TEST(NetIntersectionTest, OwnScenarioMatchesItsIntersectionJson) {
  const std::string dir = testing::ScratchDir();
  BuildScenario(ScenarioOptions{}, dir);
  const Intersection known = ReadIntersection(dir + "/intersection.json");
  NetIntersectionOptions o;
  o.net_path = dir + "/net.net.xml";
  o.tls_id = "C";
  const NetIntersection n = DescribeTrafficLight(o);
  std::multiset<std::string> want, got;
  for (const Lane& l : known.lanes)
    want.insert(l.approach + " " + l.movement + (l.signalized ? "" : " free"));
  for (const Lane& l : n.intersection.lanes)
    got.insert(l.approach + " " + l.movement + (l.signalized ? "" : " free"));
  EXPECT_EQ(got, want);
  EXPECT_EQ(n.summary.incoming_lanes, 17);
  EXPECT_EQ(n.summary.signalized, 16);
  // netconvert's own program lets the lefts run on after the throughs:
  // said, not hidden.
  EXPECT_TRUE(Mentions(n.summary, "end their green at different times"))
      << n.summary.ToString();
}

// Replaces B1's program in the net with `phases` (<phase .../> elements).
void SetProgram(const std::string& net_path, const std::string& phases) {
  std::string net = testing::ReadFileText(net_path);
  const size_t a = net.find("<tlLogic id=\"B1\"");
  ASSERT_NE(a, std::string::npos);
  const size_t b = net.find("</tlLogic>", a);
  net.replace(a, b - a,
              "<tlLogic id=\"B1\" type=\"static\" programID=\"0\" "
              "offset=\"0\">" +
                  phases);
  std::ofstream(net_path) << net;
}

// B1 with a second green for the links 0-3 at the end of the cycle and a
// clearance of its own: those two lanes are green in two phases (two
// lane-cycles per cycle), and each phase has its yellow and all-red.
TEST(NetIntersectionTest, LaneGreenTwicePerCycleAndPerPhaseClearance) {
  const std::string dir = testing::ScratchDir();
  NetIntersectionOptions o;
  o.net_path = Grid(dir, 100);  // arms of about 80 m, under the 150 m range
  o.tls_id = "B1";
  SetProgram(o.net_path,
             "<phase duration=\"30\" state=\"GGGgrrrrGGGgrrrr\"/>"
             "<phase duration=\"3\" state=\"yyyyrrrryyyyrrrr\"/>"
             "<phase duration=\"30\" state=\"rrrrGGGgrrrrGGGg\"/>"
             "<phase duration=\"3\" state=\"rrrryyyyrrrryyyy\"/>"
             "<phase duration=\"10\" state=\"GGGGrrrrrrrrrrrr\"/>"
             "<phase duration=\"4\" state=\"yyyyrrrrrrrrrrrr\"/>"
             "<phase duration=\"2\" state=\"rrrrrrrrrrrrrrrr\"/>");
  const NetIntersection n = DescribeTrafficLight(o);
  const Intersection& x = n.intersection;
  EXPECT_EQ(n.summary.incoming_lanes, 8);
  EXPECT_EQ(n.summary.described, 8) << n.summary.ToString();
  EXPECT_EQ(n.summary.green_phases, 3);
  ASSERT_EQ(x.phases.size(), 3u);
  const double clearance[3][2] = {{3, 0}, {3, 0}, {4, 2}};
  for (int p = 0; p < 3; ++p) {
    EXPECT_DOUBLE_EQ(x.phases[p].yellow_s, clearance[p][0]) << p;
    EXPECT_DOUBLE_EQ(x.phases[p].all_red_s, clearance[p][1]) << p;
  }
  EXPECT_DOUBLE_EQ(x.lost_time_s(), 12);
  std::map<std::vector<int>, int> lanes_by_greens;
  for (size_t l = 0; l < x.lanes.size(); ++l)
    ++lanes_by_greens[x.GreenPositions(0, static_cast<int>(l))];
  EXPECT_EQ(lanes_by_greens,
            (std::map<std::vector<int>, int>{{{0, 2}, 2}, {{0}, 2}, {{1}, 4}}));
  EXPECT_TRUE(Mentions(n.summary, "detection range is capped"));
  for (const Lane& l : x.lanes) {
    EXPECT_LT(l.detection_range_m, 100);
    EXPECT_DOUBLE_EQ(l.detection_range_m, l.storage_m);
  }
}

// Links 4-7 never green: those lanes cannot be described, and are named
// with the reason. Links 12-15 stay green through both green phases and
// are red only in the clearance after the second (yellow 3 s, all-red 2 s):
// green in both phases, one lane-cycle per cycle with a 5-s red.
TEST(NetIntersectionTest, WhatTheFormatCannotDescribeIsSaid) {
  const std::string dir = testing::ScratchDir();
  NetIntersectionOptions o;
  o.net_path = Grid(dir, 200);
  o.tls_id = "B1";
  SetProgram(o.net_path,
             "<phase duration=\"30\" state=\"GGGgrrrrrrrrGGGg\"/>"
             "<phase duration=\"3\" state=\"yyyyrrrrrrrrGGGg\"/>"
             "<phase duration=\"30\" state=\"rrrrrrrrGGGgGGGg\"/>"
             "<phase duration=\"3\" state=\"rrrrrrrryyyyyyyy\"/>"
             "<phase duration=\"2\" state=\"rrrrrrrrrrrrrrrr\"/>");
  const NetIntersection n = DescribeTrafficLight(o);
  EXPECT_EQ(n.summary.incoming_lanes, 8);
  EXPECT_EQ(n.summary.described, 6) << n.summary.ToString();
  EXPECT_EQ(n.summary.green_phases, 2);
  int never = 0;
  for (const std::string& p : n.summary.problems)
    never += p.find("is never green: left out") != std::string::npos;
  EXPECT_EQ(never, 2) << n.summary.ToString();
  int both = 0;
  for (size_t l = 0; l < n.intersection.lanes.size(); ++l)
    both += n.intersection.GreenPositions(0, static_cast<int>(l)) ==
            std::vector<int>{0, 1};
  EXPECT_EQ(both, 2);
  // The first phase's clearance is not one: lanes 12-15 stay green.
  EXPECT_DOUBLE_EQ(n.intersection.phases[0].yellow_s, 0);
  EXPECT_DOUBLE_EQ(n.intersection.phases[1].yellow_s, 3);
  EXPECT_DOUBLE_EQ(n.intersection.phases[1].all_red_s, 2);
}

}  // namespace
}  // namespace d2tsc
