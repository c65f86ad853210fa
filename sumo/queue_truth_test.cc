#include "sumo/queue_truth.h"

#include <gtest/gtest.h>

#include <deque>
#include <map>

#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

// A lane whose vehicles keep their tracker state between seconds.
class TestLane {
 public:
  // Adds a vehicle (front distance from the stop line, speed) that arrived
  // moving, unless `moved` is false (just inserted at speed 0); returns its
  // index for later moves.
  int Add(double front_m, double speed_m_s, bool moved = true) {
    states_.emplace_back();
    states_.back().moved = moved;
    front_.push_back(front_m);
    speed_.push_back(speed_m_s);
    return static_cast<int>(front_.size()) - 1;
  }
  void Set(int i, double front_m, double speed_m_s) {
    front_[i] = front_m;
    speed_[i] = speed_m_s;
  }
  void SetParked(int i, bool parked) { parked_[i] = parked; }
  LaneQueue Measure(int lane = 0) {
    std::vector<LaneVehicle> v;
    for (size_t i = 0; i < front_.size(); ++i)
      v.push_back({front_[i], 5.0, speed_[i], &states_[i],
                   parked_.count(i) > 0 && parked_[i]});
    return MeasureLaneQueue(lane, &v, options_);
  }
  const VehicleQueueState& state(int i) const { return states_[i]; }

 private:
  QueueTruthOptions options_;
  std::deque<VehicleQueueState> states_;
  std::vector<double> front_, speed_;
  std::map<int, bool> parked_;
};

TEST(QueueTruthTest, JamFromTheStopLineIsMeasuredToTheLastRear) {
  TestLane lane;
  lane.Add(0.5, 0.0);
  lane.Add(8.0, 0.0);    // 2.5 m gap
  lane.Add(15.5, 0.2);   // 2.5 m gap
  lane.Add(60.0, 13.0);  // approaching at speed: not queued
  const LaneQueue q = lane.Measure();
  EXPECT_DOUBLE_EQ(q.length_m, 20.5);
  EXPECT_EQ(q.vehicles, 3);
}

TEST(QueueTruthTest, VehicleStoppedFarFromAnyQueueIsNotAQueue) {
  TestLane lane;
  lane.Add(480.0, 0.0);  // stopped at the lane's upstream end
  EXPECT_DOUBLE_EQ(lane.Measure().length_m, 0.0);
  EXPECT_DOUBLE_EQ(lane.Measure().farthest_halted_m, 485.0);
  TestLane behind;
  behind.Add(0.5, 0.0);
  behind.Add(40.0, 0.0);  // 34.5 m behind the first rear: chain broken
  const LaneQueue q = behind.Measure();
  EXPECT_DOUBLE_EQ(q.length_m, 5.5);
  EXPECT_EQ(q.vehicles, 1);
}

TEST(QueueTruthTest, InsertedAtSpeedZeroCountsOnlyOnceItHasMoved) {
  TestLane lane;
  lane.Add(0.5, 0.0);
  const int inserted = lane.Add(8.0, 0.0, /*moved=*/false);
  lane.Add(15.5, 0.0);  // chains past the inserted vehicle (10 m gap)
  LaneQueue q = lane.Measure();
  EXPECT_DOUBLE_EQ(q.length_m, 20.5);
  EXPECT_EQ(q.vehicles, 2);
  // Alone, just behind the stop line, it is no queue; the old definition
  // reads one.
  TestLane alone;
  alone.Add(0.5, 0.0, /*moved=*/false);
  q = alone.Measure();
  EXPECT_DOUBLE_EQ(q.length_m, 0.0);
  EXPECT_DOUBLE_EQ(q.farthest_halted_m, 5.5);
  // Once it has moved and stopped again it is an ordinary vehicle.
  lane.Set(inserted, 8.0, 2.0);
  lane.Measure();
  lane.Set(inserted, 8.0, 0.0);
  EXPECT_EQ(lane.Measure().vehicles, 3);
}

TEST(QueueTruthTest, ParkedVehiclesNeitherJoinNorBreakTheChain) {
  TestLane lane;
  lane.Add(0.5, 0.0);
  const int bus = lane.Add(8.0, 0.0);
  lane.Add(15.5, 0.0);
  lane.SetParked(bus, true);
  EXPECT_EQ(lane.Measure().vehicles, 2);
  EXPECT_DOUBLE_EQ(lane.Measure().length_m, 20.5);
  TestLane far;
  const int parked = far.Add(300.0, 0.0);
  far.SetParked(parked, true);
  EXPECT_DOUBLE_EQ(far.Measure().length_m, 0.0);
}

TEST(QueueTruthTest, MovingVehiclesNeitherJoinNorBreakTheChain) {
  TestLane lane;
  lane.Add(0.5, 0.0);
  lane.Add(9.0, 6.0);   // a lane changer cutting through at speed
  lane.Add(20.0, 0.0);  // 14.5 m behind the first member's rear
  EXPECT_DOUBLE_EQ(lane.Measure().length_m, 25.0);
}

TEST(QueueTruthTest, DischargingQueueKeepsItsStoppedTail) {
  TestLane lane;
  const int a = lane.Add(0.5, 0.0);
  const int b = lane.Add(8.0, 0.0);
  const int c = lane.Add(15.5, 0.0);
  const int d = lane.Add(23.0, 0.0);
  const int e = lane.Add(30.5, 0.0);
  EXPECT_DOUBLE_EQ(lane.Measure().length_m, 35.5);
  // Green: the front two have left, the third is starting, the tail still
  // stands. The first standing vehicle is 23 m from the stop line, beyond the
  // 20 m gap, yet the queue has not dissolved.
  lane.Set(a, -20.0, 10.0);
  lane.Set(b, -5.0, 8.0);
  lane.Set(c, 12.0, 3.5);
  lane.Set(d, 23.0, 0.0);
  lane.Set(e, 30.5, 0.0);
  LaneQueue q = lane.Measure();
  EXPECT_DOUBLE_EQ(q.length_m, 35.5);
  EXPECT_EQ(q.vehicles, 2);
  // A new arrival stops behind the standing tail and joins it.
  const int f = lane.Add(40.0, 0.5);
  q = lane.Measure();
  EXPECT_DOUBLE_EQ(q.length_m, 45.0);
  EXPECT_EQ(q.vehicles, 3);
  // Everyone moves off: the queue has ended.
  for (int i : {d, e, f}) lane.Set(i, 10.0 + 10 * i, 5.0);
  EXPECT_DOUBLE_EQ(lane.Measure().length_m, 0.0);
}

TEST(QueueTruthTest, HysteresisKeepsCreepingVehiclesQueued) {
  TestLane lane;
  const int a = lane.Add(0.5, 0.0);
  const int b = lane.Add(8.0, 1.0);
  lane.Measure();
  ASSERT_TRUE(lane.state(b).halted);
  // Creeping at 2 m/s, between the halt and release speeds: still queued.
  lane.Set(b, 7.0, 2.0);
  EXPECT_EQ(lane.Measure().vehicles, 2);
  // Above the release speed it leaves the queue.
  lane.Set(b, 6.5, 3.5);
  EXPECT_EQ(lane.Measure().vehicles, 1);
  // A vehicle that never dropped below the halt speed never joins.
  TestLane slow;
  slow.Add(0.5, 2.0);
  EXPECT_EQ(slow.Measure().vehicles, 0);
  (void)a;
}

TEST(QueueTruthTest, MembershipDoesNotFollowAVehicleToAnotherLane) {
  TestLane lane;
  const int a = lane.Add(0.5, 0.0);
  lane.Measure(/*lane=*/0);
  ASSERT_EQ(lane.state(a).member_of, 0);
  // Measured on lane 1 it must chain in afresh: 30 m from the stop line, it
  // does not.
  lane.Set(a, 30.0, 0.0);
  EXPECT_EQ(lane.Measure(/*lane=*/1).vehicles, 0);
}

TEST(QueueTruthTest, OptionsNameTheBadField) {
  QueueTruthOptions o;
  o.release_speed_m_s = 1.0;
  try {
    o.Validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("release_speed_m_s"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace d2tsc
