#include "estimation/io/intersection.h"

#include <gtest/gtest.h>

#include "estimation/io/input_error.h"
#include "estimation/io/test_files.h"
#include "estimation/validation/synthetic_data.h"

namespace d2tsc {
namespace {

TEST(IntersectionTest, ParsesLanesPhasesAndOrders) {
  const Intersection x = ParseIntersection(testing::kTwoLaneJson, "x.json");
  ASSERT_EQ(x.lanes.size(), 3u);
  EXPECT_EQ(x.lanes[1].id, "B");
  EXPECT_DOUBLE_EQ(x.lanes[1].capacity_veh(), 20.0);
  EXPECT_FALSE(x.lanes[2].signalized);
  EXPECT_EQ(*x.GreenPosition(0, 1), 1);
  EXPECT_FALSE(x.GreenPosition(0, 2).has_value());
  EXPECT_EQ(x.phases_per_cycle(), 2);
  EXPECT_DOUBLE_EQ(x.limits.yellow_s, 3.0);
}

TEST(IntersectionTest, RoundTripsThroughJson) {
  const Intersection x = FourArmIntersection();
  const Intersection y = ParseIntersection(IntersectionToJson(x), "rt");
  ASSERT_EQ(y.lanes.size(), 17u);
  EXPECT_EQ(y.phase_orders.size(), 2u);
  EXPECT_EQ(y.phase_orders[1].phases, x.phase_orders[1].phases);
  EXPECT_EQ(y.lanes[16].signalized, false);
}

std::string ErrorOf(const std::string& json) {
  try {
    ParseIntersection(json, "bad.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(IntersectionTest, ErrorsNameTheFieldAndValue) {
  std::string j = testing::kTwoLaneJson;
  j.replace(j.find("\"movement\": \"through\""), 21,
            "\"movement\": \"through\", \"detection_range_m\": -5");
  const std::string e = ErrorOf(j);
  EXPECT_NE(e.find("bad.json"), std::string::npos) << e;
  EXPECT_NE(e.find("/lanes/0/detection_range_m"), std::string::npos) << e;
  EXPECT_NE(e.find("-5"), std::string::npos) << e;
}

TEST(IntersectionTest, UnknownLaneInPhaseIsAnError) {
  std::string j = testing::kTwoLaneJson;
  j.replace(j.find("[\"B\"]"), 5, "[\"Z\"]");
  EXPECT_NE(ErrorOf(j).find("/phases/1/lanes/0"), std::string::npos);
}

TEST(IntersectionTest, LaneWithoutGreenOrWithoutRedIsAnError) {
  std::string j = testing::kTwoLaneJson;
  j.replace(j.find("[\"B\"]"), 5, "[\"B\", \"A\"]");
  // A in both phases is red only in the clearances: a lane-cycle each.
  EXPECT_EQ(ErrorOf(j), "");
  const std::string clearance = "\"yellow_s\": 3, \"all_red_s\": 2";
  j.replace(j.find(clearance), clearance.size(),
            "\"yellow_s\": 0, \"all_red_s\": 0");
  EXPECT_NE(ErrorOf(j).find("'A' is green in every phase"), std::string::npos)
      << ErrorOf(j);
  j = testing::kTwoLaneJson;
  j.replace(j.find("[\"P1\", \"P2\"]"), 12, "[\"P2\", \"P2\"]");
  EXPECT_NE(ErrorOf(j).find("'A' is green in no phase"), std::string::npos)
      << ErrorOf(j);
}

// A lane served by two phases (an overlap), and phases with clearances of
// their own: both read, and written back the same.
TEST(IntersectionTest, LaneInTwoPhasesAndPerPhaseClearance) {
  std::string j = testing::kTwoLaneJson;
  const std::string p2 = "{\"id\": \"P2\", \"lanes\": [\"B\"]}";
  j.replace(j.find(p2), p2.size(),
            "{\"id\": \"P2\", \"lanes\": [\"B\"], \"yellow_s\": 4.5, "
            "\"all_red_s\": 0}, {\"id\": \"P3\", \"lanes\": [\"B\"]}");
  j.replace(j.find("[\"P1\", \"P2\"]"), 12, "[\"P1\", \"P2\", \"P3\"]");
  const Intersection x = ParseIntersection(j, "x.json");
  EXPECT_EQ(x.GreenPositions(0, 1), (std::vector<int>{1, 2}));
  EXPECT_EQ(x.GreenPositions(0, 0), (std::vector<int>{0}));
  EXPECT_TRUE(x.GreenPositions(0, 2).empty());
  EXPECT_DOUBLE_EQ(x.phases[0].yellow_s, 3.0);  // the limits' default
  EXPECT_DOUBLE_EQ(x.phases[1].yellow_s, 4.5);
  EXPECT_DOUBLE_EQ(x.phases[1].all_red_s, 0.0);
  // 3 + 2, 4.5 + 0, 3 + 2.
  EXPECT_DOUBLE_EQ(x.lost_time_s(), 14.5);
  EXPECT_FALSE(x.uniform_clearance());
  const Intersection y = ParseIntersection(IntersectionToJson(x), "rt");
  EXPECT_DOUBLE_EQ(y.phases[1].yellow_s, 4.5);
  EXPECT_DOUBLE_EQ(y.phases[2].all_red_s, 2.0);
  EXPECT_EQ(y.GreenPositions(0, 1), (std::vector<int>{1, 2}));
  EXPECT_TRUE(
      ParseIntersection(testing::kTwoLaneJson, "x").uniform_clearance());
  j.replace(j.find("\"yellow_s\": 4.5"), 15, "\"yellow_s\": -1");
  EXPECT_NE(ErrorOf(j).find("/phases/1/yellow_s"), std::string::npos)
      << ErrorOf(j);
}

TEST(IntersectionTest, MalformedJsonGivesLineAndColumn) {
  const std::string e = ErrorOf("{\n  \"lanes\": [\n    {\"id\": }\n]}");
  EXPECT_NE(e.find("bad.json:3"), std::string::npos) << e;
}

}  // namespace
}  // namespace d2tsc
