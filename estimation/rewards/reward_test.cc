#include "estimation/rewards/reward.h"

#include <gtest/gtest.h>

#include <cmath>

#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

LaneCycle Cycle(double interval, double flow) {
  LaneCycle c;
  c.interval_start_s = interval;
  c.interval_recorded = true;
  c.cycle_flow_veh = flow;
  return c;
}

LaneCycleEstimate Estimate(std::vector<double> delay_draws) {
  LaneCycleEstimate e;
  double sum = 0;
  for (double d : delay_draws) sum += d;
  e.delay_veh_s.mean = sum / delay_draws.size();
  e.delay_draws = std::move(delay_draws);
  return e;
}

TEST(RewardTest, FlowWeightedAndPerVehicleByHand) {
  // Interval 0: delays 100 (flow 10) and 300 (flow 30).
  //   paper: (100*10 + 300*30) / 40 = 250 veh s; per vehicle 400 / 40 = 10 s.
  const std::vector<LaneCycle> cycles = {Cycle(0, 10), Cycle(0, 30),
                                         Cycle(300, 5)};
  std::vector<LaneCycleEstimate> est = {
      Estimate({90, 110}), Estimate({300, 300}), Estimate({50, 50})};
  est[2].status = FitStatus::kTooFewSamples;  // excluded, but counted
  const std::vector<IntervalReward> r = ComputeRewards(cycles, est);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].lane_cycles, 2);
  EXPECT_EQ(r[0].fitted, 2);
  EXPECT_DOUBLE_EQ(r[0].flow_veh, 40);
  EXPECT_DOUBLE_EQ(r[0].reward_flow_weighted.mean, 250);
  EXPECT_DOUBLE_EQ(r[0].delay_per_vehicle_s.mean, 10);
  EXPECT_DOUBLE_EQ(r[0].total_delay_veh_s.mean, 400);
  // Draw by draw: totals 390 and 410.
  EXPECT_DOUBLE_EQ(r[0].total_delay_veh_s.q05, 391);
  EXPECT_DOUBLE_EQ(r[0].total_delay_veh_s.q95, 409);
  EXPECT_EQ(r[1].lane_cycles, 1);
  EXPECT_EQ(r[1].fitted, 0);
  EXPECT_TRUE(std::isnan(r[1].reward_flow_weighted.mean));
}

// The day's last cycles run past the data: their midpoints fall in an
// interval no flow row records, which gets no reward row (it used to end
// rewards.csv with an empty interval at 86400 s).
TEST(RewardTest, NoRowForAnIntervalPastTheData) {
  std::vector<LaneCycle> cycles = {Cycle(0, 10), Cycle(300, 0), Cycle(300, 0)};
  cycles[1].interval_recorded = cycles[2].interval_recorded = false;
  std::vector<LaneCycleEstimate> est = {Estimate({100}), Estimate({1}),
                                        Estimate({1})};
  est[1].status = est[2].status = FitStatus::kIncompleteFlow;
  const std::vector<IntervalReward> r = ComputeRewards(cycles, est);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].interval_start_s, 0);
  // One recorded member is enough for the interval to be reported.
  cycles[2].interval_recorded = true;
  ASSERT_EQ(ComputeRewards(cycles, est).size(), 2u);
}

}  // namespace
}  // namespace d2tsc

namespace d2tsc {
namespace {

TEST(RewardTest, PointEstimatesGiveNoInterval) {
  const std::vector<LaneCycle> cycles = {Cycle(0, 10), Cycle(0, 30)};
  const std::vector<LaneCycleEstimate> est = {Estimate({100}), Estimate({300})};
  const std::vector<IntervalReward> r = ComputeRewards(cycles, est);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_DOUBLE_EQ(r[0].total_delay_veh_s.mean, 400);
  EXPECT_DOUBLE_EQ(r[0].reward_flow_weighted.mean, 250);
  EXPECT_TRUE(std::isnan(r[0].total_delay_veh_s.q05));
  EXPECT_TRUE(std::isnan(r[0].reward_flow_weighted.q95));
}

}  // namespace
}  // namespace d2tsc

namespace d2tsc {
namespace {

// Two cycles of one lane in one interval. Independent, their totals'
// spread is sqrt(2) times one's; linked by a carried residual (the first
// did not clear), they err together and the total's interval doubles.
TEST(RewardTest, AJamsCyclesAddUpTogether) {
  std::vector<LaneCycle> cycles = {Cycle(0, 10), Cycle(0, 10), Cycle(0, 10)};
  cycles[1].start_s = 100;
  cycles[2].lane = 1;  // another lane: independent of both
  std::vector<double> up(200), down(200);
  for (int j = 0; j < 200; ++j) {
    up[j] = 100 + j;    // ascending
    down[j] = 299 - j;  // descending: independent sums would cancel
  }
  std::vector<LaneCycleEstimate> est = {Estimate(up), Estimate(down),
                                        Estimate(std::vector<double>(200, 0))};
  const IntervalReward apart = ComputeRewards(cycles, est)[0];
  // Draw by draw the two cancel: every total is 399.
  EXPECT_DOUBLE_EQ(apart.total_delay_veh_s.q05, 399);
  EXPECT_DOUBLE_EQ(apart.total_delay_veh_s.q95, 399);
  est[0].flags = kFlagOversaturated;
  const IntervalReward jam = ComputeRewards(cycles, est)[0];
  // Rank by rank: totals 200, 202, ..., 598, in the first cycle's order.
  EXPECT_DOUBLE_EQ(jam.total_delay_veh_s.mean, 399);
  EXPECT_NEAR(jam.total_delay_veh_s.q05, 200 + 2 * 0.05 * 199, 1e-9);
  EXPECT_NEAR(jam.total_delay_veh_s.q95, 200 + 2 * 0.95 * 199, 1e-9);
  // Without the lanes' jam coupling the jam's total keeps its first
  // cycle's draw order (not sorted): with the first cycle's draws shuffled
  // and another lane's draws 300 minus them, every interval total is 300 +
  // the first cycle's draw.
  const RewardOptions uncoupled{0.0};
  std::vector<double> shuffled(200), other(200);
  for (int j = 0; j < 200; ++j) {
    shuffled[j] = 100 + (j * 37) % 200;
    other[j] = 300 - shuffled[j];
  }
  est[0] = Estimate(shuffled);
  est[0].flags = kFlagOversaturated;
  est[2] = Estimate(other);
  const IntervalReward mixed = ComputeRewards(cycles, est, uncoupled)[0];
  EXPECT_NEAR(mixed.total_delay_veh_s.q05, 400 + 0.05 * 199, 1e-9);
  EXPECT_NEAR(mixed.total_delay_veh_s.q95, 400 + 0.95 * 199, 1e-9);
  // A jam on another lane does not link to this lane's cycles.
  est = {Estimate(up), Estimate(down), Estimate(std::vector<double>(200, 0))};
  est[2].flags = kFlagOversaturated;
  EXPECT_DOUBLE_EQ(ComputeRewards(cycles, est)[0].total_delay_veh_s.q95, 399);
}

}  // namespace
}  // namespace d2tsc

namespace d2tsc {
namespace {

// Two lanes jammed in one interval, each with draws 0 .. n - 1 in opposite
// orders. Paired draw by draw they cancel (every total n - 1); coupled
// comonotonically the totals are 0, 2, ..., 2(n - 1). In between, with
// normal scores of correlation rho, the totals' sd is that of two
// uniforms of correlation r = (6 / pi) asin(rho / 2) (the Gaussian
// copula's rank correlation): sqrt(2 (1 + r)) against 2 comonotone.
IntervalReward TwoJams(double rho, std::uint64_t seed, int n) {
  std::vector<LaneCycle> cycles = {Cycle(0, 10), Cycle(0, 10)};
  cycles[1].lane = 1;
  std::vector<double> up(n), down(n);
  for (int j = 0; j < n; ++j) {
    up[j] = j;
    down[j] = n - 1 - j;
  }
  std::vector<LaneCycleEstimate> est = {Estimate(up), Estimate(down)};
  est[0].flags = est[1].flags = kFlagOversaturated;
  return ComputeRewards(cycles, est, RewardOptions{rho, seed})[0];
}

double Width(const IntervalReward& r) {
  return r.total_delay_veh_s.q95 - r.total_delay_veh_s.q05;
}

TEST(RewardTest, JamsOfDifferentLanesAreCoupledByTheirCorrelation) {
  const int n = 4000;
  // Uncoupled: each jam's draws in their own order, which cancel here.
  EXPECT_DOUBLE_EQ(Width(TwoJams(0.0, 1, n)), 0.0);
  // Comonotone: totals 0, 2, ..., 2(n - 1).
  const IntervalReward como = TwoJams(1.0, 1, n);
  EXPECT_NEAR(como.total_delay_veh_s.q05, 2 * 0.05 * (n - 1), 1e-6);
  EXPECT_NEAR(como.total_delay_veh_s.q95, 2 * 0.95 * (n - 1), 1e-6);
  // The mean is the sum of the lane-cycles' means whatever the pairing.
  EXPECT_DOUBLE_EQ(como.total_delay_veh_s.mean, n - 1.0);
  for (double rho : {0.01, 0.3, 0.7}) {
    const double r = 6.0 / M_PI * std::asin(rho / 2.0);
    const double expected = std::sqrt(2.0 * (1.0 + r)) / 2.0;
    // Sampling noise of the sd of 4 000 paired draws: about 1%.
    EXPECT_NEAR(
        TwoJams(rho, 1, n).total_delay_veh_s.sd / como.total_delay_veh_s.sd,
        expected, 0.03 * expected)
        << "rho " << rho;
  }
  EXPECT_LT(Width(TwoJams(0.01, 1, n)), Width(TwoJams(0.3, 1, n)));
  EXPECT_LT(Width(TwoJams(0.3, 1, n)), Width(TwoJams(0.7, 1, n)));
  // Reproducible from the seed, and another seed pairs them otherwise.
  EXPECT_EQ(TwoJams(0.3, 7, n).total_delay_veh_s.q05,
            TwoJams(0.3, 7, n).total_delay_veh_s.q05);
  EXPECT_NE(TwoJams(0.3, 7, n).total_delay_veh_s.q25,
            TwoJams(0.3, 8, n).total_delay_veh_s.q25);
}

// The coupling only pairs draws: each lane-cycle's draws are all used once.
TEST(RewardTest, CouplingKeepsEveryLaneCyclesDraws) {
  std::vector<LaneCycle> cycles = {Cycle(0, 10), Cycle(0, 10)};
  cycles[1].lane = 1;
  std::vector<double> shuffled(200);
  for (int j = 0; j < 200; ++j) shuffled[j] = (j * 37) % 200;
  std::vector<LaneCycleEstimate> est = {Estimate(shuffled),
                                        Estimate(std::vector<double>(200, 5))};
  est[0].flags = est[1].flags = kFlagOversaturated;
  const IntervalReward r = ComputeRewards(cycles, est, RewardOptions{0.5})[0];
  // Totals are the first lane's draws plus 5: their quantiles.
  EXPECT_NEAR(r.total_delay_veh_s.q05, 5 + 0.05 * 199, 1e-9);
  EXPECT_NEAR(r.total_delay_veh_s.q50, 5 + 0.5 * 199, 1e-9);
  EXPECT_NEAR(r.total_delay_veh_s.q95, 5 + 0.95 * 199, 1e-9);
}

TEST(RewardTest, CorrelationOutsideTheUnitIntervalIsRejected) {
  try {
    ComputeRewards({}, {}, RewardOptions{1.5});
    FAIL() << "accepted a correlation of 1.5";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "jam_lane_correlation");
  }
  EXPECT_THROW(ComputeRewards({}, {}, RewardOptions{-0.1}), OptionError);
}

}  // namespace
}  // namespace d2tsc
