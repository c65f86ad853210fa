#include "estimation/cycles/lane_cycle.h"

#include <gtest/gtest.h>

#include <cmath>

namespace d2tsc {
namespace {

// Lanes A (phase 1) and B (phase 2); cycles of 100 s: green 40, yellow 3,
// all-red 2, green 50, yellow 3, all-red 2.
Intersection TwoLanes() {
  Intersection x;
  x.lanes.resize(2);
  x.lanes[0].id = "A";
  x.lanes[1].id = "B";
  x.phases = {{"P1", {0}}, {"P2", {1}}};
  x.phase_orders = {{"o", {0, 1}}};
  return x;
}

// n back-to-back 100-s cycles of these greens; the clearances per phase,
// or (empty) a yellow of 3 s and an all-red of 2 s after every phase.
DetectorLog CyclesOf(int n, std::vector<double> green,
                     std::vector<double> yellow = {},
                     std::vector<double> all_red = {}) {
  DetectorLog log;
  log.counts.resize(2);
  log.flows.resize(2);
  for (int k = 0; k < n; ++k) {
    CycleTiming c;
    c.start_s = 100.0 * k;
    c.cycle_s = 100;
    c.green_s = green;
    c.yellow_s = 3;
    c.all_red_s = 2;
    c.phase_yellow_s = yellow;
    c.phase_all_red_s = all_red;
    log.cycles.push_back(c);
  }
  return log;
}

DetectorLog Cycles(int n) { return CyclesOf(n, {40, 50}); }

TEST(LaneCycleTest, GeometryFromTheTimingPlan) {
  const Intersection x = TwoLanes();
  DetectorLog log = Cycles(3);
  LaneCycleSummary s;
  const std::vector<LaneCycle> cycles = BuildLaneCycles(x, log, 0.5, &s);
  ASSERT_EQ(cycles.size(), 4u);  // 2 per lane from 3 controller cycles
  // Lane A: green 0-40, red (yellow + all-red + phase 2) from 40 to 100.
  EXPECT_DOUBLE_EQ(cycles[0].start_s, 40);
  EXPECT_DOUBLE_EQ(cycles[0].red_s, 60);
  EXPECT_DOUBLE_EQ(cycles[0].green_s, 40);
  // Lane B: green 45-95, red from 95 to 145.
  EXPECT_EQ(cycles[2].lane, 1);
  EXPECT_DOUBLE_EQ(cycles[2].start_s, 95);
  EXPECT_DOUBLE_EQ(cycles[2].red_s, 50);
  EXPECT_DOUBLE_EQ(cycles[2].green_s, 50);
}

TEST(LaneCycleTest, TimingBreakSkipsTheCycle) {
  const Intersection x = TwoLanes();
  DetectorLog log = Cycles(3);
  log.cycles[2].start_s = 250;  // 50 s missing
  LaneCycleSummary s;
  const std::vector<LaneCycle> cycles = BuildLaneCycles(x, log, 0.5, &s);
  EXPECT_EQ(cycles.size(), 2u);
  EXPECT_EQ(s.timing_breaks, 2);  // one per lane
}

// Lane A green in P1 and P3 with a clearance and P2 between: two greens per
// cycle, 0-30 and 65-95, so two lane-cycles per cycle, reds of 35 and 5 s.
TEST(LaneCycleTest, LaneGreenInTwoPhasesHasTwoLaneCyclesPerCycle) {
  Intersection x = TwoLanes();
  x.phases = {{"P1", {0}}, {"P2", {1}}, {"P3", {0}}};
  x.phase_orders = {{"o", {0, 1, 2}}};
  // P1 green 30, P2 25, P3 30, each with a yellow of 3 and an all-red of 2.
  DetectorLog log = CyclesOf(2, {30, 25, 30});
  LaneCycleSummary s;
  std::vector<LaneCycle> cycles = BuildLaneCycles(x, log, 0.5, &s);
  // A: greens 0-30, 65-95, 100-130, 165-195; B: 35-60, 135-160.
  ASSERT_EQ(cycles.size(), 4u);
  const double want[3][4] = {{30, 35, 30, 0}, {95, 5, 30, 1}, {130, 35, 30, 1}};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(cycles[i].lane, 0);
    EXPECT_DOUBLE_EQ(cycles[i].start_s, want[i][0]) << i;
    EXPECT_DOUBLE_EQ(cycles[i].red_s, want[i][1]) << i;
    EXPECT_DOUBLE_EQ(cycles[i].green_s, want[i][2]) << i;
    EXPECT_EQ(cycles[i].cycle_index, want[i][3]) << i;
  }
  EXPECT_DOUBLE_EQ(cycles[1].prev_green_s, 30);
  EXPECT_DOUBLE_EQ(cycles[3].start_s, 60);
  EXPECT_DOUBLE_EQ(cycles[3].red_s, 75);
  // A break between the cycles (the second starts at 150) drops only the
  // lane-cycles that span it: A keeps 30-95 and 180-245.
  log.cycles[1].start_s = 150;
  cycles = BuildLaneCycles(x, log, 0.5, &(s = LaneCycleSummary{}));
  ASSERT_EQ(cycles.size(), 2u);
  EXPECT_DOUBLE_EQ(cycles[0].start_s, 30);
  EXPECT_DOUBLE_EQ(cycles[1].start_s, 180);
  EXPECT_EQ(s.timing_breaks, 2);  // one of A's, one of B's
}

// A dropped green: the second cycle skips P2 (green 0, no clearance, 45 s),
// so B's red runs from 95 s in the first cycle to 190 s in the third, one
// lane-cycle over the skipped one, while A keeps a lane-cycle per cycle.
TEST(LaneCycleTest, ASkippedPhaseExtendsItsLanesRed) {
  const Intersection x = TwoLanes();
  DetectorLog log = CyclesOf(3, {40, 50});
  log.cycles[1].cycle_s = 45;
  log.cycles[1].green_s = {40, 0};
  log.cycles[2].start_s = 145;
  LaneCycleSummary s;
  const std::vector<LaneCycle> cycles = BuildLaneCycles(x, log, 0.5, &s);
  EXPECT_EQ(s.timing_breaks, 0);
  // A: greens 0-40, 100-140, 145-185 (a 5-s red: P1's clearance alone);
  // B: greens 45-95 and 190-240.
  ASSERT_EQ(cycles.size(), 3u);
  const double want[3][6] = {// lane, start, red, green, previous green, cycle
                             {0, 40, 60, 40, 40, 1},
                             {0, 140, 5, 40, 40, 2},
                             {1, 95, 95, 50, 50, 2}};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(cycles[i].lane, want[i][0]) << i;
    EXPECT_DOUBLE_EQ(cycles[i].start_s, want[i][1]) << i;
    EXPECT_DOUBLE_EQ(cycles[i].red_s, want[i][2]) << i;
    EXPECT_DOUBLE_EQ(cycles[i].green_s, want[i][3]) << i;
    EXPECT_DOUBLE_EQ(cycles[i].prev_green_s, want[i][4]) << i;
    EXPECT_EQ(cycles[i].cycle_index, want[i][5]) << i;
  }
}

// An overlap: A green in P3 and in the next cycle's P1, and P3 has no
// clearance of its own, so A's green runs from 65 to 130 in one piece; P2
// has a 4-s yellow and a 1-s all-red of its own.
TEST(LaneCycleTest, GreensWithoutClearanceBetweenThemMerge) {
  Intersection x = TwoLanes();
  x.phases = {{"P1", {0}}, {"P2", {1}}, {"P3", {0}}};
  x.phase_orders = {{"o", {0, 1, 2}}};
  DetectorLog log = CyclesOf(3, {30, 25, 35}, {3, 4, 0}, {2, 1, 0});
  EXPECT_DOUBLE_EQ(log.cycles[0].GreenStart(2), 65);
  LaneCycleSummary s;
  const std::vector<LaneCycle> cycles = BuildLaneCycles(x, log, 0.5, &s);
  // A: greens 0-30, 65-130, 165-230, 265-300 (the data end at 300).
  std::vector<const LaneCycle*> a;
  for (const LaneCycle& c : cycles)
    if (c.lane == 0) a.push_back(&c);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_DOUBLE_EQ(a[0]->start_s, 30);
  EXPECT_DOUBLE_EQ(a[0]->red_s, 35);
  EXPECT_DOUBLE_EQ(a[0]->green_s, 65);
  EXPECT_DOUBLE_EQ(a[1]->start_s, 130);
  EXPECT_DOUBLE_EQ(a[1]->red_s, 35);
  EXPECT_DOUBLE_EQ(a[1]->green_s, 65);
  EXPECT_DOUBLE_EQ(a[1]->prev_green_s, 65);
  EXPECT_EQ(a[1]->cycle_index, 1);
  EXPECT_DOUBLE_EQ(a[2]->start_s, 230);
  EXPECT_DOUBLE_EQ(a[2]->green_s, 35);
  EXPECT_EQ(s.timing_breaks, 0);
}

// Lane A with counts every 5 s over 7 controller cycles and two 300-s
// intervals: lane-cycles 40-140, ..., 540-640; 240-340 straddles 300 and
// 540-640 runs past the last interval.
struct SplitCase {
  Intersection x = TwoLanes();
  DetectorLog log = Cycles(7);
  std::vector<LaneCycle> cycles;
  LaneCycleSummary s;
  explicit SplitCase(double (*count)(double),
                     FlowSplit split = FlowSplit::kTimeShare) {
    for (double t = 0; t < 700; t += 5) {
      log.counts[0].time_s.push_back(t);
      log.counts[0].count_veh.push_back(count(t));
    }
    log.flows[0] = {{0, 37}, {300, 41}};
    cycles = BuildLaneCycles(x, log, 0.5, &s, split);
  }
};

double Sawtooth(double t) { return std::fmod(t + 60, 100) / 10; }

TEST(LaneCycleTest, CycleFlowsAddBackToIntervalFlowsExactly) {
  SplitCase c(Sawtooth);
  double to_cycles = 0, uncovered = 0;
  for (const IntervalSplit& sp : c.s.splits) {
    if (sp.lane != 0) continue;
    EXPECT_DOUBLE_EQ(sp.to_cycles_veh + sp.to_uncovered_veh, sp.flow_veh);
    to_cycles += sp.to_cycles_veh;
    uncovered += sp.to_uncovered_veh;
  }
  double sum_cycles = 0;
  for (const LaneCycle& lc : c.cycles)
    if (lc.lane == 0) sum_cycles += lc.cycle_flow_veh;
  EXPECT_NEAR(sum_cycles, to_cycles, 1e-12);
  EXPECT_NEAR(to_cycles + uncovered, 37 + 41, 1e-12);
  // The straddling cycle is complete, the one past the data is not.
  int complete = 0;
  for (const LaneCycle& lc : c.cycles)
    if (lc.lane == 0) {
      complete += lc.flow_complete;
      if (lc.start_s == 540) {
        EXPECT_FALSE(lc.flow_complete);
      }
      if (lc.start_s == 240) {
        EXPECT_TRUE(lc.flow_complete);
      }
    }
  EXPECT_EQ(complete, 5);
}

double TwoLevels(double t) {
  // Max count 4 in lane-cycle 40-140 and 8 in 140-240, zero at every cycle
  // boundary, so x^n(s_c) - x^n(e_c) = 0 and parts follow zeta * max * T.
  if (t >= 60 && t < 120) return 4;
  if (t >= 160 && t < 220) return 8;
  return 0;
}

TEST(LaneCycleTest, ArrivalsProportionalToTheLargestCount) {
  SplitCase c(TwoLevels);
  const LaneCycle* first = nullptr;
  const LaneCycle* second = nullptr;
  for (const LaneCycle& lc : c.cycles) {
    if (lc.lane != 0) continue;
    if (lc.start_s == 40) first = &lc;
    if (lc.start_s == 140) second = &lc;
  }
  ASSERT_TRUE(first && second);
  EXPECT_NEAR(second->cycle_flow_veh, 2 * first->cycle_flow_veh, 1e-9);
}

double Two(double) { return 2; }

// Worked by hand. Lane A's lane-cycles run from the end of its green: red
// 60 s, then green 40 s ([40, 140) is green 100-140). The count is 2
// throughout, so each part is share x zeta x 2 x T. Interval [0, 300): the
// uncovered green [0, 40) (share 1 of 80), cycles 40 and 140 (share 1 of
// 200 each), and cycle 240, whose green 300-340 is past the interval: share
// 0, although 60% of its time is inside. zeta = 37 / 480. Interval
// [300, 600): cycles 240, 340, 440 (200 each); cycle 540's green starts at
// 600. So cycle 240 takes 41 / 3, and cycle 40 takes 37 x 200 / 480.
TEST(LaneCycleTest, ByGreenShareAStraddlingCycleTakesItsFlowWhereItsGreenIs) {
  SplitCase c(Two, FlowSplit::kGreenShare);
  EXPECT_EQ(c.s.fallback_intervals, 0);
  int checked = 0;
  for (const LaneCycle& lc : c.cycles) {
    if (lc.lane != 0) continue;
    if (lc.start_s == 40) {
      EXPECT_NEAR(lc.cycle_flow_veh, 37.0 * 200 / 480, 1e-9);
      ++checked;
    }
    if (lc.start_s == 240) {
      EXPECT_NEAR(lc.cycle_flow_veh, 41.0 / 3, 1e-9);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 2);
}

// By time share the same cycle takes 60% of its departures from [0, 300):
// parts 80, 200, 200 and 0.6 x 200 = 120, zeta = 37 / 600; then 0.4 x 200
// = 80 beside 200, 200 (cycles 340, 440) and 0.6 x 200 (cycle 540), zeta =
// 41 / 600.
TEST(LaneCycleTest, ByTimeShareAStraddlingCycleTakesItsFlowByItsTime) {
  SplitCase c(Two);
  for (const LaneCycle& lc : c.cycles)
    if (lc.lane == 0 && lc.start_s == 240) {
      EXPECT_NEAR(lc.cycle_flow_veh, 37.0 * 120 / 600 + 41.0 * 80 / 600, 1e-9);
    }
}

double Zero(double) { return 0; }

TEST(LaneCycleTest, FallsBackToTimeSharesWithoutCounts) {
  SplitCase c(Zero);
  EXPECT_GT(c.s.fallback_intervals, 0);
  for (const LaneCycle& lc : c.cycles)
    if (lc.lane == 0 && lc.start_s == 40) {
      EXPECT_NEAR(lc.cycle_flow_veh, 37.0 * 100 / 300, 1e-9);
      EXPECT_TRUE(lc.flow_split_fallback);
    }
}

// By green share, without counts the interval is shared by the green inside
// it: [0, 300) holds 40 s of green each of [0, 40) (uncovered), cycles 40
// and 140; cycle 240's green is in the next interval.
TEST(LaneCycleTest, ByGreenShareFallsBackToGreenTimeWithoutCounts) {
  SplitCase c(Zero, FlowSplit::kGreenShare);
  EXPECT_GT(c.s.fallback_intervals, 0);
  for (const LaneCycle& lc : c.cycles)
    if (lc.lane == 0 && lc.start_s == 40) {
      EXPECT_NEAR(lc.cycle_flow_veh, 37.0 * 40 / 120, 1e-9);
      EXPECT_TRUE(lc.flow_split_fallback);
    }
  for (const LaneCycle& lc : c.cycles)
    if (lc.lane == 0 && lc.start_s == 240) {
      EXPECT_NEAR(lc.cycle_flow_veh, 41.0 * 40 / 120, 1e-9);
    }
}

TEST(LaneCycleTest, SamplesAreRelativeToTheCycleStart) {
  SplitCase c(Sawtooth);
  const LaneCycle& lc = c.cycles[0];
  ASSERT_EQ(lc.t_s.size(), 20u);  // 40, 45, ..., 135
  EXPECT_DOUBLE_EQ(lc.t_s.front(), 0);
  EXPECT_DOUBLE_EQ(lc.count_veh[0], Sawtooth(40));
  EXPECT_FALSE(lc.count_gap);
  EXPECT_DOUBLE_EQ(lc.interval_start_s, 0);  // midpoint 90
}

}  // namespace
}  // namespace d2tsc
