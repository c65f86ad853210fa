#include "estimation/report/engineering_section.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "estimation/io/input_error.h"
#include "estimation/io/test_files.h"

namespace d2tsc {
namespace {

const char kHeader[] =
    "level,group,period,start_s,end_s,start_clock,end_clock,lane_cycles,"
    "not_fitted,vehicles,delay_veh_h,control_delay_s_veh,los,v_c,queue_p50_m,"
    "queue_p95_m,queue_max_m,spillback_share\n";

TEST(EngineeringSectionTest, DayTablesIntersectionFirstAndHoursInClockTime) {
  const std::string path = testing::ScratchDir() + "/performance.csv";
  std::ofstream(path)
      << kHeader
      << "lane,N_T1,day,0,86400,00:00,00:00,1200,0,3242,53.36,59.25,E,0.38,4,"
         "122,480,0.005\n"
      << "intersection,all,day,0,86400,00:00,00:00,19366,10,45009,594.2,"
         "47.53,D,0.36,6,73,480,0.0006\n"
      << "intersection,all,60min,25200,28800,07:00,08:00,900,0,5005,158.6,"
         "114.1,F,0.88,83,417,480,0.021\n"
      << "approach,N,60min,25200,28800,07:00,08:00,300,0,1500,60,140,F,0.95,"
         "90,450,480,nan\n";
  const std::string html = EngineeringSection(path);
  EXPECT_NE(html.find("<section id=\"engineering\">"), std::string::npos);
  // The intersection's day row comes before the lane's.
  const size_t all = html.find("intersection all"),
               lane = html.find("lane N_T1");
  ASSERT_NE(all, std::string::npos);
  ASSERT_NE(lane, std::string::npos);
  EXPECT_LT(all, lane);
  EXPECT_NE(html.find("<td>47.5</td><td>D</td>"), std::string::npos);
  EXPECT_NE(html.find("07:00&ndash;08:00"), std::string::npos);
  EXPECT_NE(html.find("<td>114.1</td><td>F</td>"), std::string::npos);
  EXPECT_NE(html.find("2.1%"), std::string::npos);  // spillback share
  // The approach is plotted, not tabled hour by hour.
  EXPECT_NE(html.find("approach N"), std::string::npos);
  EXPECT_EQ(html.find("<td>140.0</td>"), std::string::npos);
}

TEST(EngineeringSectionTest, AMissingColumnNamesTheFile) {
  const std::string path = testing::ScratchDir() + "/bad_performance.csv";
  std::ofstream(path) << "level,group\nlane,A\n";
  try {
    EngineeringSection(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.column(), "period");
  }
}

}  // namespace
}  // namespace d2tsc
