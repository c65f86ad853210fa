#include "estimation/report/audit_report.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "estimation/io/test_files.h"
#include "tests/svg_legend_check.h"

namespace d2tsc {
namespace {

// A field-data report (no truth) over two lane-cycles of one lane with a
// 100 m storage, one of them with a queue past it.
TEST(AuditReportTest, ListsImplausibleValuesAndDrawsTheStorage) {
  const std::string dir = testing::ScratchDir() + "/audit_report";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/counts.csv") << "time_s,lane,count_veh\n"
                                     << "27000,N_T1,3\n";
  Intersection x;
  Lane lane;
  lane.id = "N_T1";
  lane.signalized = true;
  lane.detection_range_m = 150;
  lane.storage_m = 100;
  x.lanes.push_back(lane);
  ValidationResult r;
  r.has_truth = false;
  for (double q : {40.0, 180.0}) {
    JoinedLaneCycle j;
    j.lane = "N_T1";
    j.start_s = q > 100 ? 27000 : 26880;
    j.red_s = 60;
    j.green_s = 60;
    j.cycle_flow_veh = 10;
    j.queue_m = j.queue_q05 = j.queue_q95 = q;
    j.delay = j.delay_q05 = j.delay_q95 = 10 * q;
    j.flags = q > 100 ? "at_storage" : "";
    j.regime = "undersaturated";
    r.lane_cycles.push_back(j);
  }
  AuditReportOptions o;
  o.intersection = x;
  o.worst_cycles = 0;
  WriteAuditReport(dir + "/report.html", r, dir, o);
  const std::string html = testing::ReadFileText(dir + "/report.html");
  EXPECT_NE(html.find("Implausible values: <b>1 lane-cycles</b>: N_T1 at "
                      "07:30, max queue 180.0 m past the lane's storage "
                      "100.0 m"),
            std::string::npos)
      << html.substr(0, 3000);
  EXPECT_NE(html.find("storage (spillback above)"), std::string::npos);
  EXPECT_NE(html.find("at storage (lower bound)"), std::string::npos);
  int plots = 0, legends = 0;
  EXPECT_EQ(testing::LegendOffTheData(html, &plots, &legends), "");
  EXPECT_EQ(plots, 2);  // queue and delay over the day, no truth scatters
  // Without a queue past storage the line says none was found.
  r.lane_cycles.pop_back();
  WriteAuditReport(dir + "/report2.html", r, dir, o);
  EXPECT_NE(testing::ReadFileText(dir + "/report2.html")
                .find("Implausible values: none"),
            std::string::npos);
}

// The verdict judges the intervals holding a jam apart from the pooled
// 5-min row, which their few intervals barely move.
TEST(AuditReportTest, TheVerdictJudgesJammedIntervalsApart) {
  const std::string dir = testing::ScratchDir() + "/audit_report_jam";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/counts.csv") << "time_s,lane,count_veh\n";
  ValidationResult r;
  r.has_truth = true;
  auto row = [&](const char* scope, const char* group, int n, double c90) {
    MetricRow m{scope, group, "interval_delay_veh_s", "model", {}};
    m.m.n = n;
    m.m.cover90 = c90;
    r.metrics.push_back(m);
  };
  row("overall", "all", 288, 0.90);
  row("regime", "jammed", 22, 0.60);
  row("regime", "cleared", 266, 0.92);
  AuditReportOptions o;
  Lane lane;
  lane.id = "N_T1";
  lane.signalized = true;
  Intersection x;
  x.lanes.push_back(lane);
  o.intersection = x;
  o.worst_cycles = 0;
  auto report = [&](const std::string& name) {
    WriteAuditReport(dir + "/" + name, r, dir, o);
    return testing::ReadFileText(dir + "/" + name);
  };
  const std::string html = report("report.html");
  EXPECT_NE(html.find("90% intervals cover 90.0% of the truths: calibrated"),
            std::string::npos)
      << html.substr(0, 3000);
  EXPECT_NE(html.find("<b>5-min totals of intervals holding a jam</b> (22 "
                      "intervals): 90% intervals cover 60.0% of the truths: "
                      "<b>too narrow</b>"),
            std::string::npos)
      << html.substr(0, 3000);
  // With standard errors: 84% +- 2 points is under the band by less than
  // two of them, 80% +- 2 by more.
  r.metrics[0].m.cover90 = 0.84;
  r.metrics[0].m.cover90_se = 0.02;
  r.metrics[0].m.clusters = 24;
  r.metrics[1].m.cover90 = 0.80;
  r.metrics[1].m.cover90_se = 0.02;
  r.metrics[1].m.clusters = 24;
  const std::string se_html = report("report_se.html");
  EXPECT_NE(se_html.find("90% intervals cover 84.0% of the truths (&plusmn; "
                         "2.0 points over 24 clusters): <b>too narrow</b>, do "
                         "not rely on them, though within twice its standard "
                         "error of the 85-95% band."),
            std::string::npos)
      << se_html.substr(0, 3000);
  EXPECT_NE(se_html.find("90% intervals cover 80.0% of the truths (&plusmn; "
                         "2.0 points over 24 clusters): <b>too narrow</b>, do "
                         "not rely on them."),
            std::string::npos)
      << se_html.substr(0, 3000);
  // The 50% intervals: 36% +- 3.6 points is under their 40-60% band by
  // less than two standard errors, 30% +- 2 by more; 50% and 41% say
  // nothing.
  r.metrics[0].m.cover90 = 0.91;
  r.metrics[0].m.cover50 = 0.361;
  r.metrics[0].m.cover50_se = 0.036;
  r.metrics[1].m.cover50 = 0.30;
  r.metrics[1].m.cover50_se = 0.02;
  const std::string c50_html = report("report_c50.html");
  EXPECT_NE(c50_html.find(
                "The 50% intervals cover 36.1% (&plusmn; 3.6 "
                "points): <b>too narrow at the centre</b> (the "
                "truths sit off the middle of the intervals, as a "
                "bias puts them), though within twice its standard error of "
                "the 40-60% band."),
            std::string::npos)
      << c50_html.substr(0, 3000);
  EXPECT_NE(c50_html.find("The 50% intervals cover 30.0% (&plusmn; 2.0 "
                          "points): <b>too narrow at the centre</b> (the "
                          "truths sit off the middle of the intervals, as a "
                          "bias puts them)."),
            std::string::npos)
      << c50_html.substr(0, 3000);
  r.metrics[1].m.cover50 = 0.70;
  EXPECT_NE(report("report_c50_wide.html")
                .find("The 50% intervals cover 70.0% (&plusmn; 2.0 points): "
                      "too wide at the centre."),
            std::string::npos);
  r.metrics[0].m.cover50 = 0.50;
  r.metrics[1].m.cover50 = 0.41;
  EXPECT_EQ(report("report_c50_in.html").find("The 50% intervals cover"),
            std::string::npos);
  // No jammed row, no line.
  r.metrics.erase(r.metrics.begin() + 1);
  EXPECT_EQ(report("report2.html").find("intervals holding a jam</b>"),
            std::string::npos);
}

}  // namespace
}  // namespace d2tsc
