#include "estimation/io/export_split.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "estimation/io/input_error.h"
#include "estimation/io/intersection.h"
#include "estimation/io/test_files.h"

namespace d2tsc {
namespace {

using testing::ScratchDir;
using testing::WriteFile;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)),
                     std::istreambuf_iterator<char>());
}

// A day file (plain CSV: the provenance is in its sidecar).
std::string Rows(const std::string& path) { return Slurp(path); }

// Hour shards. The cycle starting at 2160 s runs to 3960 s, past the first
// hour: the counts at 3600 and 3780 s and the flow interval at 3600 s
// belong to both hours; the cycle at 3960 s is the second hour's. Rows come
// out of order (the second hour's first, lanes interleaved) and leave each
// hour in time order, ties in the export's order.
TEST(ExportSplitTest, RowsGoToTheirDayAndTheDayOfTheCycleStillRunning) {
  const Intersection x = ParseIntersection(testing::kTwoLaneJson, "x.json");
  const std::string in = ScratchDir();
  const std::string counts = WriteFile(in, "counts.csv",
                                       "time_s,lane,count_veh\n"
                                       "5400,A,7\n"
                                       "180,A,1\n"
                                       "180,B,2\n"
                                       "3780,A,5\n"
                                       "3600,B,4\n"
                                       "# a comment is not a row\n"
                                       "3600,A,3\n"
                                       "\"3960\",\"A\",6\n");
  const std::string flows = WriteFile(in, "flows.csv",
                                      "interval_start_s,lane,flow_veh\n"
                                      "3600,A,9\n"
                                      "0,A,8\n");
  const std::string timing_header =
      "cycle_start_s,cycle_s,phase_order,green_1_s,green_2_s,yellow_s,"
      "all_red_s\n";
  const std::string timing = WriteFile(in, "timing.csv",
                                       timing_header +
                                           "3960,1800,o,20,20,3,2\n"
                                           "360,1800,o,20,20,3,2\n"
                                           "2160,1800,o,20,20,3,2\n");
  ExportSplitOptions o;
  o.day_s = 3600.0;
  o.max_open_files = 3;  // six files: some are closed and reopened
  const std::string out = in + "/out";
  const ExportSplitSummary s =
      SplitExport(x, counts, flows, timing, out, "# test\n", o);
  ASSERT_EQ(s.days.size(), 2u);
  EXPECT_EQ(s.days[0].name, "day_00000");
  EXPECT_EQ(s.days[1].name, "day_00001");
  EXPECT_EQ(s.counts_rows, 7);
  EXPECT_EQ(s.flows_rows, 2);
  EXPECT_EQ(s.timing_rows, 3);
  EXPECT_EQ(s.shared_counts_rows, 3);
  EXPECT_EQ(s.shared_flows_rows, 1);
  EXPECT_EQ(s.days[0].counts_rows, 5);
  EXPECT_EQ(s.days[1].counts_rows, 5);
  EXPECT_EQ(Rows(out + "/day_00000/counts.csv"),
            "time_s,lane,count_veh\n"
            "180,A,1\n180,B,2\n3600,B,4\n3600,A,3\n3780,A,5\n");
  EXPECT_EQ(Rows(out + "/day_00001/counts.csv"),
            "time_s,lane,count_veh\n"
            "3600,B,4\n3600,A,3\n3780,A,5\n3960,A,6\n5400,A,7\n");
  EXPECT_EQ(Rows(out + "/day_00000/flows.csv"),
            "interval_start_s,lane,flow_veh\n0,A,8\n3600,A,9\n");
  EXPECT_EQ(Rows(out + "/day_00001/flows.csv"),
            "interval_start_s,lane,flow_veh\n3600,A,9\n");
  EXPECT_EQ(Rows(out + "/day_00000/timing.csv"),
            timing_header + "360,1800,o,20,20,3,2\n2160,1800,o,20,20,3,2\n");
  EXPECT_EQ(Rows(out + "/day_00001/timing.csv"),
            timing_header + "3960,1800,o,20,20,3,2\n");
  EXPECT_NE(Slurp(out + "/day_00000/counts.csv-metadata.json")
                .find("\"notes\": [\n    \"test\""),
            std::string::npos);
  for (const auto& e : std::filesystem::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".unsorted"), std::string::npos);
}

TEST(ExportSplitTest, BadOptionsNameTheirField) {
  ExportSplitOptions o;
  o.day_s = 60.0;
  try {
    o.Validate();
    FAIL() << "a 60-s day accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "day_s");
  }
  o = ExportSplitOptions();
  o.max_open_files = 1;
  EXPECT_THROW(o.Validate(), OptionError);
}

TEST(ExportSplitTest, AHeaderInferWouldRefuseStopsTheSplit) {
  const Intersection x = ParseIntersection(testing::kTwoLaneJson, "x.json");
  const std::string in = ScratchDir();
  const std::string counts =
      WriteFile(in, "counts.csv", "time,lane,count_veh\n0,A,1\n");
  const std::string flows =
      WriteFile(in, "flows.csv", "interval_start_s,lane,flow_veh\n0,A,1\n");
  const std::string timing = WriteFile(
      in, "timing.csv",
      "cycle_start_s,cycle_s,phase_order,green_1_s,green_2_s,yellow_s,"
      "all_red_s\n0,50,o,20,20,3,2\n");
  EXPECT_THROW(SplitExport(x, counts, flows, timing, in + "/out", "",
                           ExportSplitOptions()),
               InputError);
}

}  // namespace
}  // namespace d2tsc
