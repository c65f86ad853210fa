// A user's own SUMO network, end to end: a netgenerate grid with its own
// demand and its own signal program; d2tsc scenario --net describes the
// centre junction, d2tsc record runs the scenario as configured and records
// it, and infer and validate run on the recording.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "tests/d2tsc_runner.h"

namespace {

using d2tsc::testing::Records;
using d2tsc::testing::RunD2tsc;
using d2tsc::testing::RunShell;
using d2tsc::testing::Slurp;

class RecordEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(
        (std::filesystem::temp_directory_path() / "d2tsc_record_e2e").string());
    std::filesystem::remove_all(*dir_);
    std::filesystem::create_directories(*dir_);
    const std::string& d = *dir_;
    ASSERT_EQ(RunShell("netgenerate --grid --grid.number 3 --grid.length 200 "
                       "--default.lanenumber 2 --default-junction-type "
                       "traffic_light --no-turnarounds true -o " +
                           d + "/grid.net.xml",
                       d + "/netgenerate.log"),
              0)
        << Slurp(d + "/netgenerate.log");
    // Through traffic both ways on both streets, and a few turns, over 40
    // minutes; SUMO's random insertion makes the arrivals random.
    std::ofstream(d + "/grid.rou.xml")
        << "<routes><vType id=\"car\" length=\"5\" minGap=\"2.5\"/>"
           "<route id=\"WE\" edges=\"A1B1 B1C1\"/>"
           "<route id=\"EW\" edges=\"C1B1 B1A1\"/>"
           "<route id=\"NS\" edges=\"B2B1 B1B0\"/>"
           "<route id=\"SN\" edges=\"B0B1 B1B2\"/>"
           "<route id=\"WN\" edges=\"A1B1 B1B2\"/>"
           "<route id=\"SE\" edges=\"B0B1 B1C1\"/>"
           "<flow id=\"a\" type=\"car\" route=\"WE\" begin=\"0\" end=\"2400\" "
           "probability=\"0.15\" departLane=\"best\"/>"
           "<flow id=\"b\" type=\"car\" route=\"EW\" begin=\"0\" end=\"2400\" "
           "probability=\"0.13\" departLane=\"best\"/>"
           "<flow id=\"c\" type=\"car\" route=\"NS\" begin=\"0\" end=\"2400\" "
           "probability=\"0.11\" departLane=\"best\"/>"
           "<flow id=\"e\" type=\"car\" route=\"SN\" begin=\"0\" end=\"2400\" "
           "probability=\"0.10\" departLane=\"best\"/>"
           "<flow id=\"f\" type=\"car\" route=\"WN\" begin=\"0\" end=\"2400\" "
           "probability=\"0.03\" departLane=\"best\"/>"
           "<flow id=\"g\" type=\"car\" route=\"SE\" begin=\"0\" end=\"2400\" "
           "probability=\"0.03\" departLane=\"best\"/></routes>\n";
    std::ofstream(d + "/grid.sumocfg")
        << "<configuration><input><net-file value=\"grid.net.xml\"/>"
           "<route-files value=\"grid.rou.xml\"/></input><time><begin "
           "value=\"0\"/><end value=\"2400\"/><step-length value=\"1\"/>"
           "</time><random_number><seed value=\"7\"/></random_number>"
           "</configuration>\n";
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string* dir_;
};
std::string* RecordEndToEnd::dir_ = nullptr;

TEST_F(RecordEndToEnd, ScenarioDescribesTheJunctionOfTheNet) {
  const std::string& d = *dir_;
  ASSERT_EQ(RunD2tsc("scenario --net " + d + "/grid.net.xml --tls B1 --out " +
                         d + "/described",
                     d + "/describe.log"),
            0)
      << Slurp(d + "/describe.log");
  EXPECT_NE(Slurp(d + "/describe.log")
                .find("8 incoming lanes, 8 described (8 signalized), 2 green "
                      "phases, cycle 90 s"),
            std::string::npos)
      << Slurp(d + "/describe.log");
  std::map<std::string, std::string> sumo_of;
  for (const auto& r : Records(d + "/described/sumo_lanes.csv"))
    sumo_of[r.at("lane")] = r.at("sumo_lane");
  EXPECT_EQ(sumo_of.size(), 8u);
  EXPECT_EQ(sumo_of["S_TR"], "B0B1_0");
  // A traffic light the net does not have: a data error naming the others.
  EXPECT_EQ(RunD2tsc("scenario --net " + d + "/grid.net.xml --tls Q --out " +
                         d + "/q",
                     d + "/q.log"),
            65);
  EXPECT_NE(Slurp(d + "/q.log").find("A0, A1"), std::string::npos);
  // Every light of the net: the four corners (two arms, never red) say why
  // they have no description; the other five are described.
  ASSERT_EQ(RunD2tsc("scenario --net " + d + "/grid.net.xml --tls all --out " +
                         d + "/all",
                     d + "/all.log"),
            0)
      << Slurp(d + "/all.log");
  const auto lights = Records(d + "/all/traffic_lights.csv");
  ASSERT_EQ(lights.size(), 9u);
  int described = 0, never_red = 0;
  for (const auto& t : lights) {
    if (!t.at("dir").empty()) {
      ++described;
      EXPECT_TRUE(std::filesystem::exists(d + "/all/" + t.at("dir") +
                                          "/intersection.json"))
          << t.at("tls");
    } else {
      never_red += t.at("error").find("stops no one") != std::string::npos;
    }
  }
  EXPECT_EQ(described, 5);
  EXPECT_EQ(never_red, 4);
}

TEST_F(RecordEndToEnd, RecordThenInferAndValidate) {
  const std::string& d = *dir_;
  const std::string rec = d + "/rec";
  ASSERT_EQ(
      RunD2tsc("record --sumocfg " + d + "/grid.sumocfg --tls B1 --out " + rec,
               d + "/record.log"),
      0)
      << Slurp(d + "/record.log");
  // The program's own cycle, as run: 90 s, greens 42 + 42, yellow 3.
  const auto timing = Records(rec + "/timing.csv");
  ASSERT_GE(timing.size(), 20u);
  // The first cycle too: the recorder reads the signal once SUMO's step has
  // switched it (read before, the first cycle was 91 s and every green
  // started 1 s late).
  for (size_t i = 0; i < timing.size(); ++i) {
    EXPECT_EQ(timing[i].at("cycle_start_s"), std::to_string(90 * i)) << i;
    EXPECT_EQ(timing[i].at("cycle_s"), "90");
    EXPECT_EQ(timing[i].at("green_1_s"), "42");
    EXPECT_EQ(timing[i].at("green_2_s"), "42");
    EXPECT_EQ(timing[i].at("yellow_1_s"), "3");
    EXPECT_EQ(timing[i].at("yellow_2_s"), "3");
    EXPECT_EQ(timing[i].at("all_red_1_s"), "0");
    EXPECT_EQ(timing[i].at("all_red_2_s"), "0");
  }
  // Lane-cycles of the truth follow each lane's own green: red 48 s, green
  // 42 s after the first.
  const auto truth = Records(rec + "/truth_lane_cycles.csv");
  ASSERT_GT(truth.size(), 100u);
  int regular = 0;
  for (const auto& r : truth)
    regular += r.at("red_s") == "48" && r.at("green_s") == "42";
  EXPECT_GT(regular, static_cast<int>(truth.size()) * 9 / 10);
  // SUMO inserts vehicles at the start of the 179 m arms, some at speed 0:
  // the literal farthest-halted definition then reads a queue the length of
  // the arm, the queue truth does not.
  int halted_at_arm = 0, queue_at_arm = 0;
  for (const auto& r : truth) {
    halted_at_arm += std::stod(r.at("max_halted_m")) > 170;
    queue_at_arm += std::stod(r.at("max_queue_m")) > 170;
  }
  EXPECT_GT(halted_at_arm, 0);
  EXPECT_EQ(queue_at_arm, 0);
  // Every fitted lane-cycle found its truth row.
  d2tsc::testing::InferAndValidateRecording(rec, d);
  if (HasFatalFailure()) return;
  int fitted = 0;
  for (const auto& r : Records(rec + "/est/lane_cycles.csv"))
    fitted += r.at("status") == "ok";
  EXPECT_GT(fitted, static_cast<int>(truth.size()) * 8 / 10);
  bool ok = false;
  const std::string report =
      d2tsc::testing::PandasReadsEveryCsv({rec, d + "/described"}, d, &ok);
  EXPECT_TRUE(ok) << report;
}

}  // namespace
