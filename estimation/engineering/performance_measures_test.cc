#include "estimation/engineering/performance_measures.h"

#include <gtest/gtest.h>

#include <cmath>

namespace d2tsc {
namespace {

TEST(PerformanceMeasuresTest, LevelOfServiceFollowsHcmThresholds) {
  EXPECT_EQ(LevelOfService(10.0, 0.5), "A");
  EXPECT_EQ(LevelOfService(10.1, 0.5), "B");
  EXPECT_EQ(LevelOfService(35.0, 0.5), "C");
  EXPECT_EQ(LevelOfService(55.0, 0.9), "D");
  EXPECT_EQ(LevelOfService(79.9, 0.9), "E");
  EXPECT_EQ(LevelOfService(80.1, 0.9), "F");
  EXPECT_EQ(LevelOfService(5.0, 1.05), "F");  // over capacity
  EXPECT_EQ(LevelOfService(NAN, 0.5), "-");
}

TEST(PerformanceMeasuresTest, ClockTimes) {
  EXPECT_EQ(ClockTime(0), "00:00");
  EXPECT_EQ(ClockTime(7 * 3600 + 45 * 60), "07:45");
  EXPECT_EQ(ClockTime(86400 + 3600), "01:00");
  EXPECT_EQ(ClockTime(3600, 3600), "00:00");
}

// Two lanes of approach N (one through, one left), and a free right turn;
// four 100-s cycles from 7:00, worked by hand.
TEST(PerformanceMeasuresTest, HandWorkedHour) {
  Intersection x;
  Lane t, l, r;
  t.id = "N_T";
  t.approach = "N";
  t.movement = "through";
  t.storage_m = 100.0;
  l.id = "N_L";
  l.approach = "N";
  l.movement = "left";
  r.id = "N_R";
  r.approach = "N";
  r.movement = "right";
  r.signalized = false;
  x.lanes = {t, l, r};
  std::vector<LaneCycle> cycles;
  std::vector<LaneCycleEstimate> est;
  const double queues_t[] = {20, 40, 60, 120};
  for (int k = 0; k < 4; ++k)
    for (int lane = 0; lane < 3; ++lane) {
      LaneCycle c;
      c.lane = lane;
      c.start_s = 25200 + 100 * k;
      c.red_s = 60;
      c.green_s = 40;
      c.cycle_flow_veh = lane == 0 ? 10 : 4;
      cycles.push_back(c);
      LaneCycleEstimate e;
      e.delay_veh_s.mean = lane == 0 ? 300 : 200;  // veh s
      e.v_n.mean = lane == 0 ? 0.1 : 0.04;         // veh/s
      e.v_s.mean = 0.5;
      e.max_queue_m.q50 = lane == 0 ? queues_t[k] : 15;
      // Capped at the storage and flagged: spillback too.
      if (lane == 0 && k == 2) e.flags = kFlagAtStorage;
      if (lane == 1 && k == 3) e.status = FitStatus::kTooFewSamples;
      est.push_back(e);
    }
  const std::vector<PerformanceRow> rows =
      ComputePerformance(x, cycles, est, PerformanceOptions{});
  auto find = [&](const std::string& level, const std::string& group,
                  const std::string& period) -> const PerformanceRow& {
    for (const PerformanceRow& r : rows)
      if (r.level == level && r.group == group && r.period == period) return r;
    ADD_FAILURE() << level << " " << group << " " << period;
    return rows.front();
  };
  // Through lane, the hour: 40 veh, 1200 veh s -> 30 s/veh, C; v/c =
  // 4 x 0.1 x 100 / (4 x 0.5 x 40) = 0.5; queues 20/40/60/120: p50 50,
  // p95 111, max 120; one of four beyond its 100 m storage and one flagged
  // at it.
  const PerformanceRow& th = find("lane", "N_T", "60min");
  EXPECT_EQ(th.lane_cycles, 4);
  EXPECT_DOUBLE_EQ(th.vehicles, 40);
  EXPECT_DOUBLE_EQ(th.control_delay_s_veh, 30);
  EXPECT_EQ(th.los, "C");
  EXPECT_DOUBLE_EQ(th.v_c, 0.5);
  EXPECT_DOUBLE_EQ(th.queue_p50_m, 50);
  EXPECT_DOUBLE_EQ(th.queue_p95_m, 111);
  EXPECT_DOUBLE_EQ(th.queue_max_m, 120);
  EXPECT_DOUBLE_EQ(th.spillback_share, 0.5);
  EXPECT_EQ(th.start_s, 25200);
  // Left lane: 3 fitted (12 veh, 600 veh s -> 50 s/veh, D), 1 not fitted,
  // no storage known.
  const PerformanceRow& left = find("movement", "N left", "60min");
  EXPECT_EQ(left.lane_cycles, 3);
  EXPECT_EQ(left.not_fitted, 1);
  EXPECT_DOUBLE_EQ(left.control_delay_s_veh, 50);
  EXPECT_EQ(left.los, "D");
  EXPECT_TRUE(std::isnan(left.spillback_share));
  // The approach (and the intersection: the right turn is left out):
  // 52 veh, 1800 veh s -> 34.6 s/veh, C; 0.5 veh-h.
  const PerformanceRow& n = find("approach", "N", "60min");
  EXPECT_DOUBLE_EQ(n.vehicles, 52);
  EXPECT_NEAR(n.control_delay_s_veh, 1800.0 / 52, 1e-12);
  EXPECT_EQ(n.los, "C");
  EXPECT_DOUBLE_EQ(n.delay_veh_h, 0.5);
  EXPECT_DOUBLE_EQ(find("intersection", "all", "day").vehicles, 52);
  // 15-min periods: 7:00-7:15 holds all four cycles (starts 7:00-7:05).
  EXPECT_EQ(find("lane", "N_T", "15min").lane_cycles, 4);
  for (const PerformanceRow& r : rows) EXPECT_NE(r.group, "N_R");
}

}  // namespace
}  // namespace d2tsc
