#include "estimation/model/newell_model.h"

#include <gtest/gtest.h>

namespace d2tsc {
namespace {

// L = 150 m, k_j = 1/7.5 (N_cap = 20), u = 15 m/s (L/u = 10 s), t^S = 25 s
// (w = 6 m/s); every arrival before the starting wave counts as queued
// (no halt time) unless a test says otherwise.
NewellLane TestLane() {
  NewellLane l;
  l.free_speed_m_s = 15.0;
  l.halt_time_s = 0.0;
  return l;
}

// Undersaturated cycle worked by hand: T_r = 60, T_g = 40, v_n = 0.1,
// v_s = 0.5, no residual queue.
TEST(NewellModelTest, UndersaturatedCycleByHand) {
  const NewellModel m(TestLane(), {60.0, 40.0, 40.0}, {0.1, 0.5, 0.0});
  // Red start: only the v_n L/u = 1 vehicle driving through the range.
  EXPECT_DOUBLE_EQ(m.Count(0.0), 1.0);
  // End of red: 6 queued plus 1 moving.
  EXPECT_DOUBLE_EQ(m.Count(60.0), 7.0);
  // 10 s into the green 5 have left: A(80) - 5 = 3.
  EXPECT_DOUBLE_EQ(m.Count(70.0), 3.0);
  // The queue clears at 0.5 (t - 60) = 0.1 t, t = 75; then moving only.
  EXPECT_DOUBLE_EQ(m.Departures(75.0), 7.5);
  EXPECT_DOUBLE_EQ(m.Count(90.0), 1.0);
  const NewellQueueDelay qd = m.QueueDelay();
  // Red triangle 0.5 x 60 x 6 = 180, discharge triangle 0.5 x 15 x 6 = 45.
  EXPECT_DOUBLE_EQ(qd.delay_veh_s, 225.0);
  EXPECT_DOUBLE_EQ(qd.departures_veh, 10.0);
  EXPECT_DOUBLE_EQ(m.CycleDepartures(), 10.0);
  EXPECT_DOUBLE_EQ(qd.end_residual_veh, 0.0);
  EXPECT_FALSE(qd.oversaturated);
  // Waves meet where 6 + 0.1 x (1/15 + 1/6) = x / 7.5: x = 6 / 0.11.
  EXPECT_NEAR(qd.max_queue_m, 6.0 / 0.11, 1e-9);
  // That is 7.27 vehicles at 7.5 m: the 6 of the red and those arriving
  // until the starting wave reaches the back, 9.09 s into the green.
  const double n = qd.max_queue_m / 7.5;
  EXPECT_NEAR(
      n, m.Arrivals(60.0 + qd.max_queue_m / 6.0 + qd.max_queue_m / 15.0), 1e-9);
}

// A queue left over from the previous cycle fills the range: at the red's
// start the jam cap is N_cap minus what the previous green discharged in the
// last t^S, and it refills at v_s as the starting wave leaves the range.
TEST(NewellModelTest, ResidualQueueRefillsTheJammedRange) {
  const NewellModel m(TestLane(), {90.0, 30.0, 30.0}, {0.4, 0.45, 30.0});
  EXPECT_DOUBLE_EQ(m.Count(0.0), 20.0 - 0.45 * 25.0);
  EXPECT_DOUBLE_EQ(m.Count(10.0), 20.0 - 0.45 * 15.0);
  EXPECT_DOUBLE_EQ(m.Count(25.0), 20.0);
  EXPECT_DOUBLE_EQ(m.Count(90.0), 20.0);
  // Green: the count falls at v_s until the wave has crossed the range, then
  // stays at N_cap - v_s t^S while the queue extends past the range.
  EXPECT_DOUBLE_EQ(m.Count(100.0), 20.0 - 4.5);
  EXPECT_DOUBLE_EQ(m.Count(119.0), 20.0 - 0.45 * 25.0);
  const NewellQueueDelay qd = m.QueueDelay();
  EXPECT_TRUE(qd.oversaturated);
  EXPECT_DOUBLE_EQ(qd.departures_veh, 0.45 * 30.0);
  EXPECT_DOUBLE_EQ(m.CycleDepartures(), 0.45 * 30.0);
  EXPECT_DOUBLE_EQ(qd.end_residual_veh, 30.0 + 0.4 * 120.0 - 0.45 * 30.0);
  // This red's queue: the waves would meet at x = 66 / (k_j - v_n (1/u +
  // 1/w)) = 1650 m, long after the cycle: its back at the cycle's end is
  // (r_0 + v_n T_c) / (k_j - v_n/u).
  const double kj = 1.0 / 7.5;
  const double current = (30.0 + 0.4 * 120.0) / (kj - 0.4 / 15.0);
  // The previous red's tail had 30 + 0.05 x 30 vehicles at its green's
  // start; its starting wave reaches its back at 31.5 / 0.04 = 787.5 m,
  // -30 + 787.5/6 = 101 s into this cycle.
  const double previous = 31.5 / (kj - 0.4 * (1.0 / 15 + 1.0 / 6));
  EXPECT_NEAR(qd.max_queue_m, previous, 1e-9);
  EXPECT_GT(previous, current);
  // Delay: the vertical queue grows all red, shrinks by 0.05/s all green.
  EXPECT_NEAR(
      qd.delay_veh_s,
      30.0 * 90.0 + 0.5 * 0.4 * 8100.0 + 66.0 * 30.0 - 0.5 * 0.05 * 900.0,
      1e-9);
}

// A vehicle needs the halt time h to halt: the last to count arrives h
// before the starting wave, so v_n h fewer vehicles make the queue.
TEST(NewellModelTest, HaltTimeShortensTheQueueOfHaltedVehicles) {
  NewellLane lane = TestLane();
  lane.halt_time_s = 3.0;
  const NewellQueueDelay qd =
      NewellModel(lane, {60.0, 40.0, 40.0}, {0.1, 0.5, 0.0}).QueueDelay();
  EXPECT_NEAR(qd.max_queue_m, (6.0 - 0.3) / 0.11, 1e-9);
  // Delay is of every vehicle, halted or not.
  EXPECT_DOUBLE_EQ(qd.delay_veh_s, 225.0);
  // Not met in the cycle: the back h before the cycle's end.
  const NewellQueueDelay over =
      NewellModel(lane, {90.0, 30.0, 30.0}, {0.4, 0.45, 30.0}).QueueDelay();
  EXPECT_NEAR(over.max_queue_m,
              std::max((30.0 + 0.4 * 117.0) / (1.0 / 7.5 - 0.4 / 15.0),
                       (31.5 - 1.2) / (1.0 / 7.5 - 0.4 * (1.0 / 15 + 1.0 / 6))),
              1e-9);
}

TEST(NewellModelTest, StorageCapsTheQueue) {
  NewellLane lane = TestLane();
  lane.storage_m = 480.0;
  const NewellModel m(lane, {90.0, 30.0, 30.0}, {0.4, 0.45, 30.0});
  EXPECT_DOUBLE_EQ(m.QueueDelay().max_queue_m, 480.0);
}

// The previous red's tail stands at the start of the cycle and its starting
// wave reaches it after t = 0: its back is the cycle's longest queue.
TEST(NewellModelTest, PreviousTailReachedAfterTheRedStarts) {
  // v_n = 0.2, v_s = 0.5, r_0 = 4, T_gp = 20: at the previous green's start
  // the vertical queue was 4 + 0.3 x 20 = 10, and k_j - 0.2 (1/15 + 1/6) =
  // 0.0866.., so its back is at 115.4 m, reached 19.2 s after the previous
  // green started, i.e. -0.77 s: before this cycle. With r_0 = 6 it is
  // 138.5 m, reached at +3.1 s.
  const NewellModel before(TestLane(), {60.0, 40.0, 20.0}, {0.2, 0.5, 4.0});
  const NewellModel after(TestLane(), {60.0, 40.0, 20.0}, {0.2, 0.5, 6.0});
  const double k = 1.0 / 7.5 - 0.2 * (1.0 / 15 + 1.0 / 6);
  // This red's queue: vertical 4 + 12 = 16 (r_0 = 4) or 18 at the green.
  EXPECT_NEAR(before.QueueDelay().max_queue_m, 16.0 / k, 1e-9);
  EXPECT_NEAR(after.QueueDelay().max_queue_m, std::max(18.0, 12.0) / k, 1e-9);
  // The tail wins when this red's queue is short: T_r = 10.
  const NewellModel short_red(TestLane(), {10.0, 40.0, 20.0}, {0.2, 0.5, 6.0});
  EXPECT_NEAR(short_red.QueueDelay().max_queue_m, 12.0 / k, 1e-9);
}

TEST(NewellModelTest, EmptyLaneHasNoQueueNoDelay) {
  const NewellQueueDelay qd =
      NewellModel(TestLane(), {60.0, 40.0, 40.0}, {0.0, 0.5, 0.0}).QueueDelay();
  EXPECT_EQ(qd.max_queue_m, 0.0);
  EXPECT_EQ(qd.delay_veh_s, 0.0);
  EXPECT_EQ(qd.departures_veh, 0.0);
}

}  // namespace
}  // namespace d2tsc
