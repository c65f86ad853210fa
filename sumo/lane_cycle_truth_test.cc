#include "sumo/lane_cycle_truth.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace d2tsc {
namespace {

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');) out.push_back(f);
  return out;
}

TEST(LaneCycleTruthTest, HeaderDefinesEveryColumn) {
  std::ostringstream out;
  WriteLaneCycleTruthHeader(out, "# provenance\n", QueueTruthOptions{});
  std::istringstream in(out.str());
  std::string comments, line, header;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0)
      comments += line + "\n";
    else
      header = line;
  }
  const std::vector<std::string> columns = Split(header);
  ASSERT_EQ(columns.size(), 14u);
  // lane, cycle_start_s, red_s and green_s are defined by the lane-cycle
  // line; every other column has a comment that names it.
  EXPECT_NE(comments.find("start of the lane's red"), std::string::npos);
  for (size_t i = 4; i < columns.size(); ++i)
    EXPECT_NE(comments.find("# " + columns[i] + ":"), std::string::npos)
        << columns[i] << " is not defined in the header";
  // Each data row has as many fields as the header.
  std::ostringstream row;
  WriteLaneCycleTruthRow(row, "N_T1", 60, 40, LaneCycleTruth{});
  EXPECT_EQ(Split(row.str().substr(0, row.str().size() - 1)).size(),
            columns.size());
}

LaneSecond Second(double queue_m, double farthest_m, double delay) {
  LaneSecond s;
  s.queue.length_m = queue_m;
  s.queue.farthest_halted_m = farthest_m;
  s.delay_veh_s = delay;
  return s;
}

TEST(LaneCycleTruthTest, AccumulatesTheCycleAndTheServedVehiclesDelay) {
  LaneCycleTruth t;
  t.start_s = 100;
  t.AddSecond(Second(30, 470, 4), 0, false, 480, 20);
  t.AddSecond(Second(0, 0, 2), 3, false, 480, 20);  // red: not cleared
  EXPECT_FALSE(t.cleared);
  t.AddSecond(Second(45, 45, 6), 1, true, 480, 20);
  EXPECT_FALSE(t.cleared);
  EXPECT_FALSE(t.at_lane_end);
  t.AddSecond(Second(461, 461, 6), 0, true, 480, 20);  // within 20 m of 480
  EXPECT_TRUE(t.at_lane_end);
  t.AddSecond(Second(0, 0, 1), 0, true, 480, 20);
  EXPECT_TRUE(t.cleared);
  EXPECT_DOUBLE_EQ(t.max_queue_m, 461);
  EXPECT_DOUBLE_EQ(t.max_farthest_halted_m, 470);
  EXPECT_DOUBLE_EQ(t.delay_veh_s, 19);
  EXPECT_EQ(t.max_pending, 3);
  ObservedVehicle a, b;
  a.time_loss_s = 30;
  b.time_loss_s = 10;
  t.AddServed(a);
  t.AddServed(b);
  std::ostringstream row;
  WriteLaneCycleTruthRow(row, "N_T1", 60, 40, t);
  const std::vector<std::string> f =
      Split(row.str().substr(0, row.str().size() - 1));
  EXPECT_EQ(f[6], "2");    // served_veh
  EXPECT_EQ(f[12], "20");  // control_delay_s_veh: (30 + 10) / 2
  EXPECT_EQ(f[13], "3");   // pending_veh
}

}  // namespace
}  // namespace d2tsc
