#include "estimation/io/detector_log.h"

#include <gtest/gtest.h>

#include "estimation/io/input_error.h"
#include "estimation/io/test_files.h"

namespace d2tsc {
namespace {

class DetectorLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::ScratchDir();
    x_ = ParseIntersection(testing::kTwoLaneJson, "x.json");
    flows_ = testing::WriteFile(
        dir_, "flows.csv", "interval_start_s,lane,flow_veh\n0,A,10\n0,B,5\n");
    timing_ = testing::WriteFile(dir_, "timing.csv",
                                 "cycle_start_s,cycle_s,phase_order,green_1_s,"
                                 "green_2_s,yellow_s,all_red_s\n"
                                 "0,100,o,40,50,3,2\n100,100,o,40,50,3,2\n");
  }
  // counts.csv of a single count: for tests of the other two files.
  std::string OneCount() {
    return testing::WriteFile(dir_, "counts.csv",
                              "time_s,lane,count_veh\n0,A,1\n");
  }
  DetectorLog Read(const std::string& counts, const std::string& flows,
                   const std::string& timing) {
    summary_ = {};
    // Row checks only: these files are mostly bad rows on purpose.
    DetectorLogOptions o;
    o.check_export = false;
    return ReadDetectorLog(x_, counts, flows, timing, o, &rejects_, &summary_);
  }
  std::string dir_, flows_, timing_;
  Intersection x_;
  RejectLog rejects_;
  DetectorLogSummary summary_;
};

TEST_F(DetectorLogTest, RowProblemsGoToRejectsWithReasons) {
  const std::string counts = testing::WriteFile(
      dir_, "counts.csv",
      "time_s,lane,count_veh\n"
      "0,A,1\n"     // kept
      "0,B,2\n"     // kept
      "5,A,-1\n"    // negative
      "5,B,2.5\n"   // non-integer
      "10,A,99\n"   // above capacity (N_cap 20, factor 1.1 -> 22)
      "10,B,3\n"    // kept
      "10,B,4\n"    // duplicate
      "7,B,4\n"     // unsorted
      "15,Q,1\n"    // unknown lane
      "15,A,22\n"   // kept: exactly at the limit
      "30,A,0\n");  // kept, after a gap
  const DetectorLog log = Read(counts, flows_, timing_);
  EXPECT_EQ(summary_.counts.read, 11);
  EXPECT_EQ(summary_.counts.kept, 5);
  EXPECT_EQ(summary_.counts.rejected, 6);
  EXPECT_EQ(summary_.counts.read,
            summary_.counts.kept + summary_.counts.rejected);
  const auto by = rejects_.CountByReason();
  EXPECT_EQ(by.at("negative_value"), 1);
  EXPECT_EQ(by.at("non_integer_value"), 1);
  EXPECT_EQ(by.at("above_capacity"), 1);
  EXPECT_EQ(by.at("duplicate_time"), 1);
  EXPECT_EQ(by.at("unsorted_time"), 1);
  EXPECT_EQ(by.at("unknown_lane"), 1);
  // A: 0 -> 15 and 15 -> 30; B: 0 -> 10 (steps above 1.5 x 5 s).
  EXPECT_EQ(by.at("gap"), 3);
  EXPECT_EQ(summary_.gaps, 3);
  EXPECT_EQ(log.counts[0].time_s, (std::vector<double>{0, 15, 30}));
  // Each reject names its line.
  for (const Reject& r : rejects_.entries()) {
    if (r.reason == RejectReason::kNegativeValue) {
      EXPECT_EQ(r.line, 4);
    }
  }
}

TEST_F(DetectorLogTest, TimingRowsThatDoNotAddUpAreRejected) {
  const std::string counts = OneCount();
  const std::string timing =
      testing::WriteFile(dir_, "timing2.csv",
                         "cycle_start_s,cycle_s,phase_order,green_1_s,green_2_"
                         "s,yellow_s,all_red_s\n"
                         "0,100,o,40,50,3,2\n"
                         "100,100,o,40,40,3,2\n"    // 90 != 100
                         "100,100,zz,40,50,3,2\n"   // unknown order
                         "100,100,o,-5,95,3,2\n"    // negative green
                         "100,100,o,40,50,3,2\n"    // kept
                         "150,100,o,40,50,3,2\n"    // overlaps
                         "400,100,o,40,50,3,2\n");  // kept after a gap
  const DetectorLog log = Read(counts, flows_, timing);
  EXPECT_EQ(summary_.timing.read, 7);
  EXPECT_EQ(summary_.timing.kept, 3);
  const auto by = rejects_.CountByReason();
  EXPECT_EQ(by.at("greens_do_not_add_up"), 1);
  EXPECT_EQ(by.at("unknown_phase_order"), 1);
  EXPECT_EQ(by.at("non_positive_duration"), 1);
  EXPECT_EQ(by.at("overlap"), 1);
  EXPECT_EQ(by.at("gap"), 1);
  ASSERT_EQ(log.cycles.size(), 3u);
  EXPECT_DOUBLE_EQ(log.cycles[1].GreenStart(1), 145.0);
}

// timing.csv's per-phase form: a yellow and an all-red per phase, added up
// per phase, and a negative clearance rejected.
TEST_F(DetectorLogTest, PerPhaseClearanceTimingIsReadAndChecked) {
  const std::string counts = OneCount();
  EXPECT_EQ(
      TimingHeader(2, true),
      (std::vector<std::string>{"cycle_start_s", "cycle_s", "phase_order",
                                "green_1_s", "green_2_s", "yellow_1_s",
                                "yellow_2_s", "all_red_1_s", "all_red_2_s"}));
  const std::string timing = testing::WriteFile(
      dir_, "timing3.csv",
      "cycle_start_s,cycle_s,phase_order,green_1_s,green_2_s,yellow_1_s,"
      "yellow_2_s,all_red_1_s,all_red_2_s\n"
      "0,100,o,40,50,0,4,0,6\n"      // kept: 40 + 0 + 50 + 10
      "100,100,o,40,50,3,4,2,6\n"    // 105 != 100
      "100,100,o,45,50,-1,4,2,0\n"   // negative yellow
      "100,100,o,40,55,0,3,0,2\n");  // kept
  const DetectorLog log = Read(counts, flows_, timing);
  EXPECT_EQ(summary_.timing.kept, 2);
  const auto by = rejects_.CountByReason();
  EXPECT_EQ(by.at("greens_do_not_add_up"), 1);
  EXPECT_EQ(by.at("non_positive_duration"), 1);
  ASSERT_EQ(log.cycles.size(), 2u);
  EXPECT_DOUBLE_EQ(log.cycles[0].GreenStart(1), 40.0);
  EXPECT_DOUBLE_EQ(log.cycles[0].Yellow(1), 4.0);
  EXPECT_DOUBLE_EQ(log.cycles[0].AllRed(1), 6.0);
  EXPECT_DOUBLE_EQ(log.cycles[1].GreenStart(1), 140.0);
}

// A green of 0 is a skipped phase (an actuated controller with no call on
// it): no clearance, a shorter cycle, and the other phases' limits still
// checked.
TEST_F(DetectorLogTest, ASkippedPhaseHasNoGreenAndNoClearance) {
  const std::string counts = OneCount();
  const std::string timing = testing::WriteFile(
      dir_, "timing4.csv",
      "cycle_start_s,cycle_s,phase_order,green_1_s,green_2_s,yellow_s,"
      "all_red_s\n"
      "0,100,o,40,50,3,2\n"    // kept
      "100,55,o,0,50,3,2\n"    // kept: P1 skipped, 55 s below the 60 s minimum
      "155,45,o,40,0,3,2\n"    // kept: P2 skipped
      "200,5,o,0,0,3,2\n"      // nothing served
      "200,100,o,5,85,3,2\n"   // P1's 5 s below the 10 s minimum green
      "200,60,o,0,60,3,2\n");  // 65 != 60: the skipped phase has no clearance
  const DetectorLog log = Read(counts, flows_, timing);
  EXPECT_EQ(summary_.timing.kept, 3);
  const auto by = rejects_.CountByReason();
  EXPECT_EQ(by.at("non_positive_duration"), 1);
  EXPECT_EQ(by.at("outside_timing_limits"), 1);
  EXPECT_EQ(by.at("greens_do_not_add_up"), 1);
  ASSERT_EQ(log.cycles.size(), 3u);
  EXPECT_TRUE(log.cycles[1].Skipped(0));
  EXPECT_FALSE(log.cycles[1].Skipped(1));
  EXPECT_DOUBLE_EQ(log.cycles[1].Yellow(0), 0.0);
  EXPECT_DOUBLE_EQ(log.cycles[1].AllRed(0), 0.0);
  EXPECT_DOUBLE_EQ(log.cycles[1].GreenStart(1), 100.0);
  EXPECT_DOUBLE_EQ(log.cycles[2].Yellow(0), 3.0);
  for (const Reject& r : rejects_.entries())
    if (r.reason == RejectReason::kNonPositiveDuration) {
      EXPECT_EQ(r.line, 5);
      EXPECT_NE(r.detail.find("no phase served"), std::string::npos)
          << r.detail;
    }

  // The per-phase form must give a skipped phase no clearance of its own.
  rejects_ = RejectLog{};
  const std::string per_phase = testing::WriteFile(
      dir_, "timing5.csv",
      "cycle_start_s,cycle_s,phase_order,green_1_s,green_2_s,yellow_1_s,"
      "yellow_2_s,all_red_1_s,all_red_2_s\n"
      "0,100,o,40,50,3,4,2,1\n"    // kept
      "100,54,o,0,50,0,3,0,1\n"    // kept: P1 skipped
      "154,57,o,0,50,3,3,0,1\n");  // P1 skipped with a yellow
  const DetectorLog log2 = Read(counts, flows_, per_phase);
  EXPECT_EQ(summary_.timing.kept, 2);
  ASSERT_EQ(rejects_.entries().size(), 1u);
  const Reject& r = rejects_.entries()[0];
  EXPECT_EQ(r.line, 4);
  EXPECT_NE(r.detail.find("phase 1 skipped (green 0) but yellow=3"),
            std::string::npos)
      << r.detail;
  ASSERT_EQ(log2.cycles.size(), 2u);
  EXPECT_DOUBLE_EQ(log2.cycles[1].GreenStart(1), 100.0);
}

TEST_F(DetectorLogTest, StructuralErrorsNameFileLineColumnAndValue) {
  const std::string bad_number = testing::WriteFile(
      dir_, "c1.csv", "time_s,lane,count_veh\n0,A,1\n5,A,three\n");
  try {
    Read(bad_number, flows_, timing_);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.column(), "count_veh");
    EXPECT_EQ(e.value(), "three");
    EXPECT_NE(std::string(e.what()).find("c1.csv:3"), std::string::npos);
  }
  const std::string bad_header =
      testing::WriteFile(dir_, "c2.csv", "time,lane,count_veh\n0,A,1\n");
  EXPECT_THROW(Read(bad_header, flows_, timing_), InputError);
  const std::string bad_fields =
      testing::WriteFile(dir_, "c3.csv", "time_s,lane,count_veh\n0,A\n");
  try {
    Read(bad_fields, flows_, timing_);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
  }
}

TEST_F(DetectorLogTest, FlowProblemsAreRejected) {
  const std::string counts = OneCount();
  const std::string flows = testing::WriteFile(
      dir_, "f.csv",
      "# comment lines are skipped\n"
      "interval_start_s,lane,flow_veh\n0,A,10\n0,B,-2\n300,A,999\n600,A,4.5\n"
      "900,A,8\n");
  const DetectorLog log = Read(counts, flows, timing_);
  EXPECT_EQ(summary_.flows.read, 5);
  EXPECT_EQ(summary_.flows.kept, 2);
  const auto by = rejects_.CountByReason();
  EXPECT_EQ(by.at("negative_value"), 1);
  EXPECT_EQ(by.at("above_capacity"), 1);
  EXPECT_EQ(by.at("non_integer_value"), 1);
  EXPECT_EQ(by.at("gap"), 1);  // 300..900 missing for A
  EXPECT_EQ(log.flows[0].size(), 2u);
}

TEST_F(DetectorLogTest, RejectsCsvHasOneRowPerEntry) {
  const std::string counts = testing::WriteFile(
      dir_, "counts.csv", "time_s,lane,count_veh\n0,A,-1\n0,B,1\n");
  Read(counts, flows_, timing_);
  rejects_.WriteCsv(dir_ + "/rejects.csv", "# test\n");
  std::ifstream in(dir_ + "/rejects.csv");
  std::string line, last;
  int rows = 0;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') {
      ++rows;
      last = line;
    }
  EXPECT_EQ(rows, 2);  // header + one reject
  EXPECT_NE(last.find(",2,negative_value,"), std::string::npos) << last;
}

}  // namespace
}  // namespace d2tsc
