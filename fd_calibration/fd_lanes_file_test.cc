#include "fd_calibration/fd_lanes_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "estimation/io/input_error.h"
#include "estimation/io/test_files.h"
#include "fd_calibration/calibration_report.h"

namespace d2tsc {
namespace {

Intersection TwoLanes() {
  Intersection x;
  for (const char* id : {"A", "B"}) {
    Lane lane;
    lane.id = id;
    x.lanes.push_back(lane);
  }
  return x;
}

FdCalibrationResult OneCalibratedLane() {
  FdCalibrationResult r;
  LaneFdCalibration a;
  a.lane = "B";
  a.detection_range_m = 150;
  a.fd = {7.1, 28.5, 12.25};
  a.capacity_veh_s = 0.5123;
  auto identified = [](double prior, double value, double lo, double hi) {
    FdParameterEstimate e;
    e.prior = prior;
    e.value = e.fitted = value;
    e.sd = (hi - lo) / 3.3;
    e.lo90 = lo;
    e.hi90 = hi;
    e.boot_bias = 0.01;
    e.status = FdParameterStatus::kIdentified;
    e.calibrated = true;
    return e;
  };
  a.jam_spacing_m = identified(7.5, 7.1, 6.9, 7.3);
  a.starting_wave_time_s = identified(25, 28.5, 27, 30);
  a.free_speed_m_s.prior = a.free_speed_m_s.value = 13.9;
  a.free_speed_m_s.fitted = 5.0;
  a.free_speed_m_s.status = FdParameterStatus::kAtBound;
  a.note = "free speed kept: 3 free-flow samples, need 30";
  r.lanes.push_back(a);
  return r;
}

TEST(FdLanesFileTest, RoundTripOverridesListedLanesOnly) {
  const std::string path = testing::ScratchDir() + "/fd_lanes.json";
  WriteFdLanesJson(path, "test", OneCalibratedLane());
  Intersection x = TwoLanes();
  EXPECT_EQ(ApplyFdLanesJson(path, &x), 1);
  EXPECT_DOUBLE_EQ(x.lanes[0].fd.jam_spacing_m, 7.5);  // A not listed
  EXPECT_DOUBLE_EQ(x.lanes[1].fd.jam_spacing_m, 7.1);
  EXPECT_DOUBLE_EQ(x.lanes[1].fd.starting_wave_time_s, 28.5);
  EXPECT_DOUBLE_EQ(x.lanes[1].fd.free_speed_m_s, 12.25);
  // Only the identified parameters are listed as calibrated.
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"starting_wave_time_s\"\n"), std::string::npos);
  EXPECT_EQ(text.find("\"free_speed_m_s\"\n"), std::string::npos) << text;
}

TEST(FdLanesFileTest, LeavesOutLanesWorseOnHeldOutDays) {
  const std::string path = testing::ScratchDir() + "/fd_holdout.json";
  FdCalibrationResult r = OneCalibratedLane();
  r.lanes[0].holdout_cycles = 50;
  r.lanes[0].holdout_count_rmse_prior = 0.5;
  r.lanes[0].holdout_count_rmse = 0.6;
  WriteFdLanesJson(path, "test", r);
  Intersection x = TwoLanes();
  EXPECT_EQ(ApplyFdLanesJson(path, &x), 0);
  EXPECT_DOUBLE_EQ(x.lanes[1].fd.jam_spacing_m, 7.5);
}

TEST(FdLanesFileTest, BadFieldsNameFilePointerAndValue) {
  const std::string path = testing::ScratchDir() + "/fd_bad.json";
  auto expect = [&](const std::string& text, const std::string& pointer,
                    const std::string& value) {
    std::ofstream(path) << text;
    Intersection x = TwoLanes();
    try {
      ApplyFdLanesJson(path, &x);
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.column(), pointer) << text;
      EXPECT_EQ(e.value(), value) << text;
    }
  };
  expect(R"({"lanes":[{"id":"Z","jam_spacing_m":7,"starting_wave_time_s":25,)"
         R"("free_speed_m_s":13}]})",
         "/lanes/0/id", "\"Z\"");
  expect(R"({"lanes":[{"id":"A","jam_spacing_m":-7,"starting_wave_time_s":25,)"
         R"("free_speed_m_s":13}]})",
         "/lanes/0/jam_spacing_m", "-7");
  expect(R"({"lanes":[{"id":"A","jam_spacing_m":7,"free_speed_m_s":13}]})",
         "/lanes/0/starting_wave_time_s", "");
  expect(R"({"lanes":[{"id":"A","jam_spacing_m":7,"starting_wave_time_s":25,)"
         R"("free_speed_m_s":13},{"id":"A","jam_spacing_m":7,)"
         R"("starting_wave_time_s":25,"free_speed_m_s":13}]})",
         "/lanes/1/id", "\"A\"");
}

TEST(CalibrationReportTest, CsvRoundTripAndSectionHasAPlotPerLane) {
  const std::string path = testing::ScratchDir() + "/fd_calibration.csv";
  FdCalibrationResult r = OneCalibratedLane();
  r.lanes.push_back(r.lanes[0]);
  r.lanes[1].lane = "A";
  WriteFdCalibrationCsv(path, "# test\n", r);
  const std::vector<LaneFdCalibration> back = ReadFdCalibrationCsv(path);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].lane, "B");
  EXPECT_DOUBLE_EQ(back[0].fd.jam_spacing_m, 7.1);
  EXPECT_DOUBLE_EQ(back[0].jam_spacing_m.lo90, 6.9);
  EXPECT_DOUBLE_EQ(back[0].jam_spacing_m.boot_bias, 0.01);
  EXPECT_TRUE(back[0].jam_spacing_m.calibrated);
  EXPECT_FALSE(back[0].free_speed_m_s.calibrated);
  EXPECT_EQ(back[0].free_speed_m_s.status, FdParameterStatus::kAtBound);
  EXPECT_DOUBLE_EQ(back[0].free_speed_m_s.fitted, 5.0);
  EXPECT_TRUE(std::isnan(back[0].free_speed_m_s.sd));
  EXPECT_NEAR(back[0].capacity_veh_s, r.lanes[0].capacity_veh_s, 1e-9);
  // Quoted, the comma survives.
  EXPECT_EQ(back[0].note, "free speed kept: 3 free-flow samples, need 30");
  const std::string html = FdCalibrationSection(
      back, {{"B", {{0.0, 40.0, 900.0}, {100.0, 120.0, 1700.0}}}});
  EXPECT_NE(html.find("<section id=\"fd_calibration\">"), std::string::npos);
  int svgs = 0;
  for (size_t p = html.find("<svg"); p != std::string::npos;
       p = html.find("<svg", p + 1))
    ++svgs;
  EXPECT_EQ(svgs, 2);
}

// The recommendation follows the statuses and the held-out fit.
TEST(CalibrationReportTest, RecommendationPerLane) {
  LaneFdCalibration a = OneCalibratedLane().lanes[0];
  a.converged = true;
  a.rounds = 2;
  a.count_rmse_prior = 0.6;
  a.count_rmse = 0.5;
  EXPECT_EQ(RecommendFd(a).kind, FdRecommendation::kUse);
  EXPECT_NE(RecommendFd(a).html.find("--holdout"), std::string::npos);
  a.holdout_cycles = 100;
  a.holdout_count_rmse_prior = 0.50;
  a.holdout_count_rmse = 0.45;
  EXPECT_EQ(RecommendFd(a).kind, FdRecommendation::kUse);
  a.holdout_count_rmse = 0.503;  // within 1%
  EXPECT_EQ(RecommendFd(a).kind, FdRecommendation::kEither);
  a.holdout_count_rmse = 0.52;
  EXPECT_EQ(RecommendFd(a).kind, FdRecommendation::kDoNotUse);
  // Nothing identified: keep the defaults, and say why.
  for (FdParameterEstimate* e : {&a.jam_spacing_m, &a.starting_wave_time_s}) {
    e->status = FdParameterStatus::kTooFewData;
    e->calibrated = false;
  }
  a.cap_cycles = 3;
  const FdRecommendation keep = RecommendFd(a);
  EXPECT_EQ(keep.kind, FdRecommendation::kKeepDefaults);
  EXPECT_NE(keep.html.find("search bound (5.00)"), std::string::npos)
      << keep.html;
  EXPECT_NE(keep.html.find("3 such cycles"), std::string::npos) << keep.html;
  EXPECT_EQ(FdConvergenceText(a), "converged in 2 rounds");
  a.converged = false;
  a.last_move = 0.0447;
  EXPECT_EQ(FdConvergenceText(a), "2 rounds, not converged (last move 4.47%)");
}

}  // namespace
}  // namespace d2tsc
