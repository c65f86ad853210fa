#include "estimation/report/lane_verdict.h"

#include <gtest/gtest.h>

namespace d2tsc {
namespace {

JoinedLaneCycle Row(const std::string& lane, const std::string& flags,
                    double queue_m, double delay, double truth_delay) {
  JoinedLaneCycle j;
  j.lane = lane;
  j.flags = flags;
  j.queue_m = queue_m;
  j.delay = delay;
  j.delay_q05 = delay - 10;
  j.delay_q95 = delay + 10;
  j.true_delay_veh_s = truth_delay;
  return j;
}

TEST(LaneVerdictTest, EachReasonLeadsToItsVerdict) {
  Intersection x;
  for (const char* id : {"good", "spill", "jam", "miss", "free"}) {
    Lane l;
    l.id = id;
    l.storage_m = 100.0;
    l.signalized = std::string(id) != "free";
    x.lanes.push_back(l);
  }
  ValidationResult r;
  for (int i = 0; i < 20; ++i) {
    // Calibrated lanes: the truth outside the 90% interval on 2 of 20.
    const double t = i % 10 == 9 ? 150 : 100;
    r.lane_cycles.push_back(Row("good", "", 30, 360, t + 260));
    // 2 of 20 at the 100 m storage (flagged; one also an old estimate's
    // queue past it): 10% > 5%.
    r.lane_cycles.push_back(Row("spill",
                                i < 2 ? "oversaturated;at_storage" : "",
                                i < 1   ? 150
                                : i < 2 ? 95
                                        : 30,
                                100, t));
    // 6 of 20 oversaturated: 30% > 20%.
    r.lane_cycles.push_back(
        Row("jam", i < 6 ? "oversaturated" : "", 60, 100, t));
    // Truth outside the interval on 10 of 20.
    r.lane_cycles.push_back(Row("miss", "", 30, 100, i < 10 ? 200 : 100));
    r.lane_cycles.push_back(Row("free", "", 0, 0, 0));
  }
  const std::vector<LaneVerdict> v =
      JudgeLanes(x, r, /*with_truth=*/true, LaneVerdictOptions{});
  ASSERT_EQ(v.size(), 4u);  // the free right turn is not judged
  EXPECT_EQ(v[0].verdict, "good");
  EXPECT_TRUE(v[0].reasons.empty());
  EXPECT_DOUBLE_EQ(v[0].delay_veh_h, 2.0);  // 20 x 360 veh s
  EXPECT_EQ(v[1].verdict, "do-not-use");
  EXPECT_DOUBLE_EQ(v[1].storage_share, 0.1);
  EXPECT_EQ(v[2].verdict, "caution");
  EXPECT_NE(v[2].reasons[0].find("oversaturated on 30%"), std::string::npos);
  EXPECT_EQ(v[3].verdict, "do-not-use");
  EXPECT_DOUBLE_EQ(v[3].cover90, 0.5);
  // Without truth the coverage is not judged.
  const std::vector<LaneVerdict> field =
      JudgeLanes(x, r, /*with_truth=*/false, LaneVerdictOptions{});
  EXPECT_EQ(field[3].verdict, "good");
  EXPECT_TRUE(std::isnan(field[3].cover90));
  const std::string html = LaneVerdictHtml(v);
  EXPECT_NE(html.find("do-not-use"), std::string::npos);
  EXPECT_NE(html.find("spillback upstream"), std::string::npos);
}

}  // namespace
}  // namespace d2tsc
