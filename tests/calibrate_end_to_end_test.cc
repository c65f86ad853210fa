// `d2tsc calibrate` on a congested SUMO morning, where the truth is known
// from the vehicle type: jam spacing = length 5 m + minGap 2.5 m = 7.5 m.
// The bundled day (demand scale 1) has too few cycles whose counts reach
// the range's capacity on most lanes; at scale 1.3 the through lanes have
// 40-60 such cycles in four hours.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/d2tsc_runner.h"

namespace {

using d2tsc::testing::InferInputs;
using d2tsc::testing::Records;
using d2tsc::testing::RunD2tsc;
using d2tsc::testing::Slurp;

TEST(CalibrateEndToEnd, RecoversSumoJamSpacingAndFeedsInfer) {
  const std::string d =
      (std::filesystem::temp_directory_path() / "d2tsc_calibrate").string();
  std::filesystem::remove_all(d);
  const std::string sample = d + "/morning";
  ASSERT_EQ(RunD2tsc("scenario --out " + d + "/scenario", d + ".log"), 0)
      << Slurp(d + ".log");
  ASSERT_EQ(RunD2tsc("simulate --scenario " + d +
                         "/scenario --day 0 --begin 6"
                         " --hours 10 --demand-scale 1.3 --out " +
                         sample,
                     d + ".log"),
            0)
      << Slurp(d + ".log");
  ASSERT_EQ(RunD2tsc("calibrate " + InferInputs(sample) + " --out " + d +
                         "/cal --rounds 1 --bootstrap 10",
                     d + ".log"),
            0)
      << Slurp(d + ".log");
  const auto rows = Records(d + "/cal/fd_calibration.csv");
  ASSERT_EQ(rows.size(), 16u);  // the signalized lanes
  int checked = 0;
  for (const auto& r : rows) {
    if (std::stoi(r.at("cap_cycles")) < 40) continue;
    ++checked;
    EXPECT_EQ(r.at("jam_spacing_status"), "identified") << r.at("lane");
    // Its interval holds it.
    EXPECT_LE(std::stod(r.at("jam_spacing_lo90_m")),
              std::stod(r.at("jam_spacing_m")));
    EXPECT_GE(std::stod(r.at("jam_spacing_hi90_m")),
              std::stod(r.at("jam_spacing_m")));
    EXPECT_NEAR(std::stod(r.at("jam_spacing_m")), 7.5, 0.15) << r.at("lane");
    // The starting wave of SUMO's Krauss drivers: 4-7 m/s over 150 m.
    const double t_s = std::stod(r.at("starting_wave_time_s"));
    EXPECT_GT(t_s, 150.0 / 7.0) << r.at("lane");
    EXPECT_LT(t_s, 150.0 / 4.0) << r.at("lane");
    // The joint misfit falls; the count part alone may rise a little where
    // the capacity and free-flow terms pull the other way.
    EXPECT_LT(std::stod(r.at("objective")), std::stod(r.at("objective_prior")))
        << r.at("lane");
    EXPECT_LT(std::stod(r.at("count_rmse_veh")),
              1.01 * std::stod(r.at("count_rmse_prior_veh")))
        << r.at("lane");
  }
  EXPECT_GE(checked, 8);
  const std::string html = Slurp(d + "/cal/calibration.html");
  EXPECT_NE(html.find("<section id=\"fd_calibration\">"), std::string::npos);

  // infer takes the file: the run succeeds and records it; an unknown lane
  // is an error naming the JSON pointer.
  const std::string fd = d + "/cal/fd_lanes.json";
  ASSERT_EQ(RunD2tsc("synth --out " + d + "/day --hours 0.5 --start 28800",
                     d + "/synth.log"),
            0);
  ASSERT_EQ(RunD2tsc("infer " + InferInputs(d + "/day") + " --fd " + fd +
                         " --iterations 200 --out " + d + "/est",
                     d + "/infer.log"),
            0)
      << Slurp(d + "/infer.log");
  EXPECT_NE(Slurp(d + "/est/lane_cycles.csv-metadata.json").find("--fd " + fd),
            std::string::npos);
  std::string bad = Slurp(fd);
  bad.replace(bad.find("\"N_L\""), 5, "\"XX\"");
  std::ofstream(d + "/bad.json") << bad;
  EXPECT_EQ(RunD2tsc("infer " + InferInputs(d + "/day") + " --fd " + d +
                         "/bad.json --out " + d + "/est2",
                     d + "/bad.log"),
            65);  // data error
  EXPECT_NE(Slurp(d + "/bad.log").find("/lanes/0/id"), std::string::npos)
      << Slurp(d + "/bad.log");
  // calibrate's CSVs read with pandas' defaults.
  bool ok = false;
  const std::string report =
      d2tsc::testing::PandasReadsEveryCsv({d + "/cal"}, d, &ok);
  EXPECT_TRUE(ok) << report;
}

}  // namespace
