// End-to-end runs of `d2tsc scenario` and `d2tsc simulate` (SUMO through
// libsumo), feeding `d2tsc infer`.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/d2tsc_runner.h"
#include "tests/svg_legend_check.h"

namespace {

using d2tsc::testing::ExpectFeasibleScenarioPlans;
using d2tsc::testing::InferInputs;
using d2tsc::testing::Rows;
using d2tsc::testing::RunD2tsc;
using d2tsc::testing::Slurp;

class SimulateEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = (std::filesystem::temp_directory_path() / "d2tsc_sim_e2e").string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    ASSERT_EQ(RunD2tsc("scenario --out " + dir_ + "/scenario",
                       dir_ + "/scenario.log"),
              0)
        << Slurp(dir_ + "/scenario.log");
    // 15 minutes from midnight, twice with the same seed; 45 minutes into
    // the morning peak.
    for (const char* run : {"a", "b"})
      ASSERT_EQ(RunD2tsc("simulate --scenario " + dir_ +
                             "/scenario --day 2 --hours 0.25"
                             " --controller balance --out " +
                             dir_ + "/" + run,
                         dir_ + "/" + run + ".log"),
                0)
          << Slurp(dir_ + "/" + run + ".log");
    ASSERT_EQ(RunD2tsc("simulate --scenario " + dir_ +
                           "/scenario --day 2 --begin 7.5"
                           " --hours 8.25 --controller balance --out " +
                           dir_ + "/peak",
                       dir_ + "/peak.log"),
              0)
        << Slurp(dir_ + "/peak.log");
  }
  static std::string dir_;
};
std::string SimulateEndToEnd::dir_;

TEST_F(SimulateEndToEnd, InferAcceptsTheOutputWithZeroRejects) {
  const std::string d = dir_ + "/a";
  ASSERT_EQ(RunD2tsc("infer " + InferInputs(d) + " --out " + d + "/est",
                     d + "/infer.log"),
            0)
      << Slurp(d + "/infer.log");
  const std::string log = Slurp(d + "/infer.log");
  EXPECT_NE(log.find("+ rejected 0 (gaps 0)"), std::string::npos) << log;
  EXPECT_GT(Rows(d + "/est/lane_cycles.csv").size(), 100u);
  // Every fitted lane-cycle has a ground-truth row with the same key.
  std::map<std::string, int> truth;
  for (const auto& r : Rows(d + "/truth_lane_cycles.csv"))
    truth[r[0] + "@" + r[1]] = 1;
  int matched = 0, ok = 0;
  for (const auto& r : Rows(d + "/est/lane_cycles.csv")) {
    if (r[8] != "ok") continue;
    ++ok;
    matched += truth.count(r[0] + "@" + r[1]);
  }
  EXPECT_GT(ok, 100);
  EXPECT_EQ(matched, ok);
}

// The chain simulate -> infer -> validate -> report, with the report opened
// in headless Chromium.
TEST_F(SimulateEndToEnd, ValidateAndReportRenderInChromium) {
  const std::string d = dir_ + "/peak";
  ASSERT_EQ(
      RunD2tsc("infer " + InferInputs(d) + " --out " + d + "/est --seed 4",
               d + "/infer.log"),
      0)
      << Slurp(d + "/infer.log");
  ASSERT_EQ(RunD2tsc("validate --estimates " + d + "/est --truth " + d +
                         " --out " + d + "/val",
                     d + "/validate.log"),
            0)
      << Slurp(d + "/validate.log");
  const std::string table = Slurp(d + "/validate.log");
  for (const char* s :
       {"overall", "beyond_range", "naive", "interval_delay_veh_s", "R-hat"})
    EXPECT_NE(table.find(s), std::string::npos) << s << "\n" << table;
  const auto metrics = Rows(d + "/val/metrics.csv");
  ASSERT_GT(metrics.size(), 20u);
  // scope,group,quantity,estimator,n,mae,bias,r2,mape_n,mape,...
  std::map<std::string, double> beyond_mape;
  int beyond_n = 0;
  for (const auto& m : metrics) {
    if (m[0] == "overall" && m[2] == "delay_veh_s" && m[3] == "model") {
      EXPECT_GT(std::stod(m[7]), 0.9) << "lane-cycle delay R^2";
    }
    if (m[0] == "regime" && m[1] == "beyond_range" && m[2] == "max_queue_m") {
      beyond_mape[m[3]] = std::stod(m[9]);
      beyond_n = std::stoi(m[4]);
    }
  }
  // Queues past the camera range (the peak has a dozen): the estimates pass
  // it too, far closer than the counts-as-queue estimate, which cannot.
  ASSERT_GE(beyond_n, 5);
  EXPECT_LT(beyond_mape["model"], 0.15);
  EXPECT_LT(beyond_mape["model"], 0.6 * beyond_mape["naive"]);
  ASSERT_EQ(RunD2tsc("calibrate " + InferInputs(d) + " --estimates " + d +
                         "/est --out " + d + "/cal --bootstrap 5",
                     d + "/calibrate.log"),
            0)
      << Slurp(d + "/calibrate.log");
  ASSERT_EQ(
      RunD2tsc("report --estimates " + d + "/est --truth " + d + " --out " + d +
                   "/report.html --worst 3" + " --calibration " + d + "/cal",
               d + "/report.log"),
      0)
      << Slurp(d + "/report.log");
  const std::string html = Slurp(d + "/report.html");
  EXPECT_NE(html.find("<section id=\"calibration\">"), std::string::npos);
  EXPECT_NE(html.find("<section id=\"fd_calibration\">"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  const std::string chromium =
      "chromium --headless --no-sandbox --disable-gpu --disable-quic "
      "--no-first-run "
      "--disable-background-networking --disable-component-update "
      "--disable-sync "
      "--user-data-dir=" +
      d + "/chrome-profile ";
  const std::string dom = d + "/dom.html", png = d + "/report.png";
  ASSERT_EQ(std::system((chromium + "--dump-dom file://" + d +
                         "/report.html > " + dom + " 2> " + d + "/chrome.log")
                            .c_str()),
            0)
      << Slurp(d + "/chrome.log");
  const std::string rendered = Slurp(dom);
  for (const char* id :
       {"id=\"verdict\"", "id=\"lane_verdicts\"", "id=\"calibration\"",
        "id=\"metrics\"", "id=\"lanes\"", "id=\"cycles\"", "id=\"flagged\"",
        "id=\"fd_calibration\""})
    EXPECT_NE(rendered.find(id), std::string::npos) << id;
  // Navigation complete: every section is linked, every link has a target,
  // and no id is used twice.
  std::map<std::string, int> ids, links;
  for (size_t p = rendered.find(" id=\""); p != std::string::npos;
       p = rendered.find(" id=\"", p + 1))
    ++ids[rendered.substr(p + 5, rendered.find('"', p + 5) - p - 5)];
  for (size_t p = rendered.find("href=\"#"); p != std::string::npos;
       p = rendered.find("href=\"#", p + 1))
    ++links[rendered.substr(p + 7, rendered.find('"', p + 7) - p - 7)];
  for (const auto& [id, n] : ids) EXPECT_EQ(n, 1) << "id used twice: " << id;
  for (const auto& [link, n] : links)
    EXPECT_EQ(ids.count(link), 1u) << "link to nothing: #" << link;
  for (size_t p = rendered.find("<section id=\""); p != std::string::npos;
       p = rendered.find("<section id=\"", p + 1)) {
    const std::string id =
        rendered.substr(p + 13, rendered.find('"', p + 13) - p - 13);
    EXPECT_EQ(links.count(id), 1u) << "section not in the navigation: " << id;
  }
  // Every lane of the per-lane index has its plots.
  for (const char* lane : {"N_L", "E_T1", "S_TR", "W_TR"})
    EXPECT_EQ(links.count(std::string("lane-") + lane), 1u) << lane;
  // No legend over the plotted data, on the SVG geometry as rendered.
  int plots = 0, legends = 0;
  EXPECT_EQ(d2tsc::testing::LegendOffTheData(rendered, &plots, &legends), "");
  EXPECT_GE(plots, 16 * 4);
  EXPECT_GE(legends, 16 * 2);
  size_t svgs = 0;
  for (size_t p = rendered.find("<svg"); p != std::string::npos;
       p = rendered.find("<svg", p + 1))
    ++svgs;
  EXPECT_GE(svgs, 16u * 4u + 3u);  // 4 per signalized lane + detailed cycles
  EXPECT_EQ(rendered.find("parsererror"), std::string::npos);
  ASSERT_EQ(std::system((chromium + "--screenshot=" + png +
                         " --window-size=1280,1000 file://" + d +
                         "/report.html 2>> " + d + "/chrome.log")
                            .c_str()),
            0);
  EXPECT_GT(std::filesystem::file_size(png), 20000u);
  // The first screen (verdict and lane verdicts), for whoever reads the log.
  std::cout << "report first screen: " << png << " ("
            << std::filesystem::file_size(png) << " bytes)\n";
}

TEST_F(SimulateEndToEnd, StopLineFlowsEqualTheVehiclesThatLeft) {
  // departed = crossed + still on the approaches, and the flows add up to the
  // crossings.
  const std::string log = Slurp(dir_ + "/a.log");
  long departed = 0, crossed = 0, left = 0;
  ASSERT_EQ(std::sscanf(log.substr(log.find("departed")).c_str(),
                        "departed %ld, crossed %ld, on approaches at end %ld",
                        &departed, &crossed, &left),
            3)
      << log;
  EXPECT_GT(departed, 50);
  EXPECT_EQ(departed, crossed + left);
  double flow = 0;
  for (const auto& r : Rows(dir_ + "/a/flows.csv")) flow += std::stod(r[2]);
  // 15 minutes are whole intervals, so every crossing is in a flow row.
  EXPECT_EQ(static_cast<long>(flow), crossed);
}

TEST_F(SimulateEndToEnd, SameSeedGivesIdenticalFiles) {
  for (const char* f :
       {"counts.csv", "flows.csv", "timing.csv", "truth_lane_cycles.csv",
        "truth_intervals.csv", "routes.rou.xml"})
    EXPECT_EQ(Slurp(dir_ + "/a/" + f), Slurp(dir_ + "/b/" + f)) << f;
}

// --max-cycle holds Webster's peak cycles at the site's maximum.
TEST_F(SimulateEndToEnd, TheSitesMaximumCycleReachesTheController) {
  double longest[2] = {0, 0};
  for (int capped : {0, 1}) {
    const std::string out = dir_ + "/webster_cap" + std::to_string(capped);
    ASSERT_EQ(RunD2tsc("simulate --scenario " + dir_ +
                           "/scenario --day 2 --begin 7.5 --hours 8 "
                           "--controller webster --saturation-flow 0.45" +
                           std::string(capped ? " --max-cycle 80" : "") +
                           " --out " + out,
                       out + ".log"),
              0)
        << Slurp(out + ".log");
    // The first interval runs the 120 s start-up plan.
    for (const auto& r : Rows(out + "/timing.csv"))
      if (std::stod(r[0]) >= 7.5 * 3600 + 420)
        longest[capped] = std::max(longest[capped], std::stod(r[1]));
  }
  EXPECT_GT(longest[0], 80);  // the peak asks for more
  EXPECT_LE(longest[1], 80);
  EXPECT_GT(longest[1], 60);
}

// The plan table through the command line: 80 s cycles until 0.1 h, 150 s
// after, for tod and for max-pressure on its cycles; --plans with another
// controller is a usage error.
TEST_F(SimulateEndToEnd, TimeOfDayPlansRunThroughTheCommand) {
  const std::string plans = dir_ + "/plans.csv";
  std::ofstream(plans) << "begin_h,cycle_s,NS_T,NS_L,EW_T,EW_L\n"
                          "0,80,3,1,3,1\n0.1,150,3,1,3,1\n";
  for (const char* kind : {"tod", "max-pressure-tod"}) {
    const std::string out = dir_ + "/" + kind;
    ASSERT_EQ(RunD2tsc("simulate --scenario " + dir_ +
                           "/scenario --day 2 --hours 0.25 --controller " +
                           kind + " --plans " + plans + " --out " + out,
                       out + ".log"),
              0)
        << Slurp(out + ".log");
    // Before the first decision (300 s) the fixed plan runs; a decision
    // takes effect at the next cycle boundary.
    int early = 0, late = 0;
    for (const auto& r : Rows(out + "/timing.csv")) {
      const double start = std::stod(r[0]), cycle = std::stod(r[1]);
      if (start < 300) continue;
      if (start < 600) {
        EXPECT_EQ(cycle, 80) << kind << " " << start;
        ++early;
      } else {
        EXPECT_EQ(cycle, 150) << kind << " " << start;
        ++late;
      }
    }
    EXPECT_GT(early, 1) << kind;
    EXPECT_GT(late, 1) << kind;
  }
  EXPECT_EQ(RunD2tsc("simulate --scenario " + dir_ +
                         "/scenario --day 2 --hours 0.25 --controller webster "
                         "--plans " +
                         plans + " --out " + dir_ + "/wrong",
                     dir_ + "/wrong.log"),
            64)
      << Slurp(dir_ + "/wrong.log");
  EXPECT_NE(Slurp(dir_ + "/wrong.log").find("plans"), std::string::npos);
}

TEST_F(SimulateEndToEnd, PlansRespectMinimumGreensAndCycleBounds) {
  const auto rows = ExpectFeasibleScenarioPlans(dir_ + "/peak/timing.csv");
  ASSERT_FALSE(rows.empty());
  // The peak runs the leading-left order.
  EXPECT_EQ(rows.back()[2], "lead");
}

TEST_F(SimulateEndToEnd, PeakQueuesSpillBeyondTheCameraRange) {
  int beyond = 0, total = 0;
  for (const auto& r : Rows(dir_ + "/peak/truth_lane_cycles.csv")) {
    if (std::stod(r[1]) < 7.75 * 3600) continue;  // after 15 min of warm-up
    ++total;
    beyond += std::stod(r[4]) > 150;
  }
  ASSERT_GT(total, 100);
  EXPECT_GT(beyond, total / 20);  // some, not all
  EXPECT_LT(beyond, total * 9 / 10);
}

// simulate's files (the data and the truth) read with pandas' defaults.
TEST_F(SimulateEndToEnd, EveryCsvOutputReadsWithPandasDefaults) {
  bool ok = false;
  const std::string report = d2tsc::testing::PandasReadsEveryCsv(
      {dir_ + "/a", dir_ + "/peak"}, dir_, &ok);
  EXPECT_TRUE(ok) << report;
}

}  // namespace
