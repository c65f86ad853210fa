#include "estimation/inference/fit_input_dump.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "estimation/inference/test_newell_lane.h"

namespace d2tsc {
namespace {

using nlohmann::json;

struct Fit {
  const LaneCycle* cycle;
  const GpFactor* factor;
  CarriedState carried;
};

// Lines of the dump written from the fits, added in the order given.
std::vector<json> DumpOf(const testing::NewellLaneDay& day,
                         const std::vector<Fit>& fits) {
  const NewellOptions priors;
  const Box box = NewellBox(day.lane, ParameterBounds{}, priors);
  const NewellLane lane = NewellLaneOf(day.lane, priors.halt_time_s);
  FitInputDump dump;
  for (const Fit& f : fits) {
    const NewellCycle geometry = ToNewellCycle(*f.cycle, f.carried);
    const NewellCycleDensity target(*f.cycle, day.lane, *f.factor, priors, box,
                                    f.carried);
    const NewellQuantities quantities(lane, geometry, f.cycle, f.factor);
    const LaplaceProposal laplace{Point3(0.1, 0.45, 0.5),
                                  Eigen::Matrix3d::Identity() * 1e-3};
    dump.Add(*f.cycle, "L" + std::to_string(f.cycle->lane), *f.factor, lane,
             geometry, target, quantities, box, &laplace, true);
  }
  const std::string path =
      (std::filesystem::temp_directory_path() / "d2tsc_fit_input_dump.jsonl")
          .string();
  EXPECT_EQ(dump.Write(path), 3);
  std::ifstream in(path);
  std::vector<json> lines;
  for (std::string line; std::getline(in, line);)
    lines.push_back(json::parse(line));
  return lines;
}

// The backward pass refits a lane-cycle: its last fit is the one kept.
// Records come in (lane, start) order and factors are numbered in that
// order, whatever the order the lanes' threads added them in, so the file
// does not depend on the thread count.
TEST(FitInputDump, KeepsEachLaneCyclesLastFitInLaneAndTimeOrder) {
  testing::NewellLaneDay day;
  GpKernelOptions other = day.gp;
  other.h0 = 0.9;
  const GpFactor wide(day.cycles[0].t_s, other);
  LaneCycle a = day.cycles[5], b = day.cycles[2], c = day.cycles[7];
  a.lane = 1;
  b.lane = 1;
  c.lane = 0;
  CarriedState forward;
  forward.demand_veh_s = 0.1;
  CarriedState smoothed = forward;
  smoothed.smoothed = true;
  smoothed.smoothed_r0_veh = 3.0;
  smoothed.smoothed_v_n = 0.2;
  const std::vector<json> lines = DumpOf(day, {{&a, &wide, forward},
                                               {&b, day.factor.get(), forward},
                                               {&c, &wide, forward},
                                               {&a, &wide, smoothed}});
  ASSERT_EQ(lines.size(), 5u);  // 2 factors, 3 lane-cycles
  EXPECT_EQ(lines[0]["factor"], 0);
  EXPECT_EQ(lines[1]["factor"], 1);
  EXPECT_FALSE(lines[0].contains("lane"));
  // Factor 0 is the first record's (c's, the wide kernel's): its log
  // normaliser is that factor's.
  EXPECT_DOUBLE_EQ(lines[0]["log_normaliser"].get<double>(),
                   wide.log_normaliser());
  const json& rc = lines[2];
  const json& rb = lines[3];
  const json& ra = lines[4];
  EXPECT_EQ(rc["lane_id"], "L0");
  EXPECT_EQ(rb["start_s"].get<double>(), b.start_s);
  EXPECT_EQ(ra["start_s"].get<double>(), a.start_s);
  EXPECT_EQ(rc["factor"], 0);
  EXPECT_EQ(rb["factor"], 1);
  EXPECT_EQ(ra["factor"], 0);
  // a's record is its second fit: the arrival prior around the smoothed
  // rate (log mean log 0.2), not around the demand.
  EXPECT_NEAR(ra["prior"]["log_arrival"][1].get<double>(), std::log(0.2),
              1e-12);
  EXPECT_GT(
      std::abs(rb["prior"]["log_arrival"][1].get<double>() - std::log(0.2)),
      0.1);
  // Check points: the two fixed places and the Laplace mean, each with a
  // finite log density equal to the density's own.
  ASSERT_EQ(ra["checks"].size(), 3u);
  const NewellOptions priors;
  const NewellCycleDensity target(
      a, day.lane, wide, priors, NewellBox(day.lane, ParameterBounds{}, priors),
      smoothed);
  for (const json& p : ra["checks"]) {
    const Point3 x(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    EXPECT_DOUBLE_EQ(p[3].get<double>(), target(x));
  }
}

}  // namespace
}  // namespace d2tsc
