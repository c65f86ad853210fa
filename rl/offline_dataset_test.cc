#include "rl/offline_dataset.h"

#include <gtest/gtest.h>

#include <cmath>

#include "estimation/io/input_error.h"
#include "estimation/io/test_files.h"

namespace d2tsc {
namespace {

// Two signalized lanes A (phase P1), B (P2) and a free right turn R; one
// order; 100-s cycles with greens (40, 50) and lost time 10 s. Flows and
// counts over four 5-min intervals, rewards for intervals 1-3.
struct Toy {
  Intersection x = ParseIntersection(testing::kTwoLaneJson, "two-lane");
  DetectorLog log;
  std::string rewards_csv;

  explicit Toy(const std::string& dir) {
    log.counts.resize(3);
    log.flows.resize(3);
    for (int l = 0; l < 3; ++l) {
      // A sample at t covers (t - 5, t]. Lane A counts 1 in interval 0,
      // 2 in interval 1, ...; B twice that.
      for (double t = 5; t <= 1200; t += 5) {
        log.counts[l].time_s.push_back(t);
        log.counts[l].count_veh.push_back((l + 1) * std::ceil(t / 300));
      }
      for (int k = 0; k < 4; ++k)
        log.flows[l].push_back({300.0 * k, 10.0 * (k + 1) + l});
    }
    for (int c = 0; c < 12; ++c) {
      CycleTiming t;
      t.start_s = 100.0 * c;
      t.cycle_s = 100;
      t.green_s = {40, 50};
      t.yellow_s = 3;
      t.all_red_s = 2;
      log.cycles.push_back(t);
    }
    rewards_csv = testing::WriteFile(
        dir, "rewards.csv",
        "interval_start_s,reward_flow_weighted_mean\n0,nan\n300,11\n600,"
        "12\n900,13\n");
  }
};

TEST(OfflineDatasetTest, TransitionsPairEachPlanWithTheIntervalItGoverns) {
  const std::string dir = testing::ScratchDir();
  const Toy toy(dir);
  OfflineDataset d;
  OfflineDatasetSummary summary;
  AppendDay(toy.x, toy.log, toy.rewards_csv, 7, {}, &d, &summary);
  // Decisions at the end of intervals 0..3: at 300 and 600 complete; at 900
  // the next state needs interval 3's end (1200) with a cycle after it.
  EXPECT_EQ(summary.decisions, 4);
  EXPECT_EQ(summary.kept, 2);
  EXPECT_EQ(summary.skipped.at("no_cycle_starts_in_interval"), 2);
  ASSERT_EQ(d.size(), 2);
  // flow_A, flow_B, count_A, count_B, order_o, ppl_1, ppl_2.
  ASSERT_EQ(d.state_size, 7);
  EXPECT_EQ(d.state_names[0], "flow_A");
  EXPECT_EQ(d.state_names[6], "ppl_2");
  EXPECT_EQ(d.day[0], 7);
  EXPECT_DOUBLE_EQ(d.decision_s[0], 300);
  // State at 300: interval 0's flows (10, 11) and mean counts (1, 2).
  const std::vector<float> s0(d.state.begin(), d.state.begin() + 7);
  EXPECT_EQ(s0, (std::vector<float>{10, 11, 1, 2, 1, 10, 11}));
  // Next state: interval 1's (20, 21; 2, 4).
  EXPECT_FLOAT_EQ(d.next_state[0], 20);
  EXPECT_FLOAT_EQ(d.next_state[3], 4);
  EXPECT_FLOAT_EQ(d.state[7], 20);  // the second transition starts there
  // Reward of interval 1 (the one the plan at 300 governs), negated.
  EXPECT_FLOAT_EQ(d.reward[0], -11);
  EXPECT_FLOAT_EQ(d.reward[1], -12);
  // Action: cycle 100 in [60, 180] and spare 100 - 10 - 20 = 70 split
  // (30, 40) / 70.
  EXPECT_NEAR(d.action[0], 40.0 / 120, 1e-6);
  EXPECT_NEAR(d.action[1], 30.0 / 70, 1e-6);
  EXPECT_NEAR(d.action[2], 40.0 / 70, 1e-6);
}

TEST(OfflineDatasetTest, WriteReadRoundTrip) {
  const std::string dir = testing::ScratchDir();
  const Toy toy(dir);
  OfflineDataset d;
  OfflineDatasetSummary summary;
  AppendDay(toy.x, toy.log, toy.rewards_csv, 1, {}, &d, &summary);
  AppendDay(toy.x, toy.log, toy.rewards_csv, 2, {}, &d, &summary);
  d.ComputeStatistics();
  EXPECT_FLOAT_EQ(d.state_mean[0], 15);
  EXPECT_FLOAT_EQ(d.reward_mean, -11.5);
  EXPECT_FLOAT_EQ(d.state_sd[4], 1.0f);  // constant one-hot
  WriteOfflineDataset(dir + "/ds", "# test\n", d);
  const OfflineDataset back = ReadOfflineDataset(dir + "/ds");
  EXPECT_EQ(back.size(), 4);
  EXPECT_EQ(back.day, d.day);
  EXPECT_EQ(back.state, d.state);
  EXPECT_EQ(back.action.size(), d.action.size());
  for (size_t i = 0; i < d.action.size(); ++i)
    EXPECT_NEAR(back.action[i], d.action[i], 1e-6);
  EXPECT_EQ(back.reward, d.reward);
  EXPECT_EQ(back.state_mean, d.state_mean);
  EXPECT_EQ(back.state_names, d.state_names);
}

// The control's r_t from ground truth, worked by hand: A's cycle at 0 s
// (midpoint 30 s) and B's at 100 s (midpoint 210 s) fall in [0, 300): (100
// veh s x 5 + 50 x 10) / 15; A's at 250 s (midpoint 300 s) in [300, 600);
// the free right turn R counts in neither.
TEST(OfflineDatasetTest, TruthRewardsAreThePapersRewardOfTheTrueDelays) {
  const std::string dir = testing::ScratchDir();
  const Intersection x = ParseIntersection(testing::kTwoLaneJson, "x");
  const std::string header =
      "lane,cycle_start_s,red_s,green_s,max_queue_m,delay_veh_s,served_veh\n";
  const std::string path = testing::WriteFile(
      dir, "truth_lane_cycles.csv",
      header +
          "A,0,30,30,20,100,5\nB,100,200,20,30,50,10\nR,0,30,30,5,900,9\n"
          "A,250,60,40,10,30,3\n");
  const std::map<long long, double> r = TruthRewards(path, x);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r.at(0), 1000.0 / 15, 1e-9);
  EXPECT_NEAR(r.at(300000), 30.0, 1e-9);
  const std::string bad = testing::WriteFile(
      dir, "bad.csv", header + "A,0,30,30,20,100,5\nQ,0,30,30,20,100,5\n");
  try {
    TruthRewards(bad, x);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.column(), "lane");
  }
}

TEST(OfflineDatasetTest, PhasePoolingCanBeSwitchedOff) {
  const std::string dir = testing::ScratchDir();
  const Toy toy(dir);
  OfflineDataset d;
  OfflineDatasetSummary summary;
  OfflineDatasetOptions o;
  o.features.phase_pooling = false;
  AppendDay(toy.x, toy.log, toy.rewards_csv, 1, o, &d, &summary);
  EXPECT_EQ(d.state_size, 5);
  EXPECT_FALSE(d.phase_pooling);
}

TEST(OfflineDatasetTest, ADayOfAnotherIntersectionIsAnError) {
  const std::string dir = testing::ScratchDir();
  const Toy toy(dir);
  OfflineDataset d;
  OfflineDatasetSummary summary;
  AppendDay(toy.x, toy.log, toy.rewards_csv, 1, {}, &d, &summary);
  Intersection other = toy.x;
  other.lanes[0].id = "A2";  // another lane set: other column names
  try {
    AppendDay(other, toy.log, toy.rewards_csv, 2, {}, &d, &summary);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.value(), "day 2");
    EXPECT_NE(std::string(e.what()).find("one intersection"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(d.size(), 2);  // the first day's transitions only
}

}  // namespace
}  // namespace d2tsc
