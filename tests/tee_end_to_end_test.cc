// The second bundled network, end to end (data/networks/tee): a T-junction
// built here from its plain XML with netconvert, whose signal program has
// three phases with clearances of their own and a left-turn lane green in
// two of them, and whose side street is shorter than the camera range.
// d2tsc scenario --net describes it, d2tsc record runs it as configured,
// and infer and validate run on the recording.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "estimation/io/intersection.h"
#include "tests/d2tsc_runner.h"

namespace {

using d2tsc::testing::Records;
using d2tsc::testing::RunD2tsc;
using d2tsc::testing::RunShell;
using d2tsc::testing::Slurp;
namespace fs = std::filesystem;

class TeeEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ =
        new std::string((fs::temp_directory_path() / "d2tsc_tee_e2e").string());
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    const char* source = std::getenv("D2TSC_SOURCE_DIR");
    ASSERT_NE(source, nullptr);
    for (const auto& e :
         fs::directory_iterator(std::string(source) + "/data/networks/tee"))
      fs::copy_file(e.path(), *dir_ + "/" + e.path().filename().string());
    ASSERT_EQ(RunShell("cd " + *dir_ +
                           " && netconvert -n tee.nod.xml -e tee.edg.xml -x "
                           "tee.con.xml -i tee.tll.xml -o tee.net.xml",
                       *dir_ + "/netconvert.log"),
              0)
        << Slurp(*dir_ + "/netconvert.log");
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string* dir_;
};
std::string* TeeEndToEnd::dir_ = nullptr;

TEST_F(TeeEndToEnd, ScenarioDescribesThreeApproachesAndTheTwiceGreenLane) {
  const std::string& d = *dir_;
  ASSERT_EQ(RunD2tsc("scenario --net " + d + "/tee.net.xml --tls C --out " + d +
                         "/described",
                     d + "/describe.log"),
            0)
      << Slurp(d + "/describe.log");
  EXPECT_NE(Slurp(d + "/describe.log")
                .find("5 incoming lanes, 5 described (5 signalized), 3 green "
                      "phases, cycle 73 s"),
            std::string::npos)
      << Slurp(d + "/describe.log");
  const d2tsc::Intersection x =
      d2tsc::ReadIntersection(d + "/described/intersection.json");
  ASSERT_EQ(x.phases.size(), 3u);
  // tee.tll.xml: A 30 s + 3 + 2, S 20 s + 4 + 1, L 10 s + 3 + 0.
  const double clearance[3][2] = {{3, 2}, {4, 1}, {3, 0}};
  for (int p = 0; p < 3; ++p) {
    EXPECT_DOUBLE_EQ(x.phases[p].yellow_s, clearance[p][0]) << p;
    EXPECT_DOUBLE_EQ(x.phases[p].all_red_s, clearance[p][1]) << p;
  }
  std::map<std::string, std::vector<int>> greens;
  for (size_t l = 0; l < x.lanes.size(); ++l)
    greens[x.lanes[l].id] = x.GreenPositions(0, static_cast<int>(l));
  EXPECT_EQ(greens, (std::map<std::string, std::vector<int>>{{"W_TR", {0}},
                                                             {"W_T", {0}},
                                                             {"E_T", {0}},
                                                             {"E_L", {0, 2}},
                                                             {"S_LR", {1}}}));
  const d2tsc::Lane& side = x.lanes[*x.LaneIndex("S_LR")];
  EXPECT_LT(side.detection_range_m, 90);
  EXPECT_DOUBLE_EQ(side.detection_range_m, side.storage_m);
  EXPECT_EQ(x.lanes[*x.LaneIndex("W_T")].detection_range_m, 150);
}

TEST_F(TeeEndToEnd, RecordThenInferAndValidate) {
  const std::string& d = *dir_;
  const std::string rec = d + "/rec";
  ASSERT_EQ(RunD2tsc("record --sumocfg " + d +
                         "/tee.sumocfg --tls C --end 2400 --out " + rec,
                     d + "/record.log"),
            0)
      << Slurp(d + "/record.log");
  // timing.csv's per-phase form, as the program runs it.
  const auto timing = Records(rec + "/timing.csv");
  ASSERT_GE(timing.size(), 30u);
  // The first cycle too: the recorder reads the signal once SUMO's step has
  // switched it (read before, the first cycle was 74 s and every green
  // started 1 s late).
  for (size_t i = 0; i < timing.size(); ++i) {
    EXPECT_EQ(timing[i].at("cycle_start_s"), std::to_string(73 * i)) << i;
    EXPECT_EQ(timing[i].at("cycle_s"), "73");
    EXPECT_EQ(timing[i].at("green_1_s"), "30");
    EXPECT_EQ(timing[i].at("green_3_s"), "10");
    EXPECT_EQ(timing[i].at("yellow_2_s"), "4");
    EXPECT_EQ(timing[i].at("all_red_2_s"), "1");
    EXPECT_EQ(timing[i].at("all_red_3_s"), "0");
  }
  // The left-turn lane has two lane-cycles per cycle in the truth, reds of
  // 30 s (after A: S's phase and both clearances) and 3 s (L's yellow).
  const auto truth = Records(rec + "/truth_lane_cycles.csv");
  int left = 0, through = 0, left_regular = 0;
  for (const auto& r : truth) {
    if (r.at("lane") == "E_L") {
      ++left;
      left_regular += (r.at("red_s") == "30" && r.at("green_s") == "10") ||
                      (r.at("red_s") == "3" && r.at("green_s") == "30");
    }
    through += r.at("lane") == "W_T";
  }
  EXPECT_GE(left, 2 * through - 2);
  EXPECT_GT(left_regular, left * 9 / 10);
  // The estimator's lane-cycles are the truth's, one for one.
  d2tsc::testing::InferAndValidateRecording(rec, d);
  if (HasFatalFailure()) return;
  std::map<std::string, const std::map<std::string, std::string>*> overall;
  const auto metrics = Records(rec + "/val/metrics.csv");
  for (const auto& r : metrics)
    if (r.at("scope") == "overall" && r.at("quantity") == "max_queue_m")
      overall[r.at("estimator")] = &r;
  ASSERT_EQ(overall.size(), 2u);
  // 40 minutes, seed 1: R^2 0.885, MAE 4.4 m against the naive 5.0 m.
  EXPECT_GT(std::stod(overall["model"]->at("r2")), 0.8);
  EXPECT_LT(std::stod(overall["model"]->at("mae")),
            std::stod(overall["naive"]->at("mae")));
  EXPECT_GT(std::stod(overall["model"]->at("n")), 150);
}

}  // namespace
