#include "fd_calibration/fd_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

// A one-phase "intersection" whose lanes share a 100-s cycle.
Intersection TwoLanes() {
  Intersection x;
  for (const char* id : {"A", "B"}) {
    Lane lane;
    lane.id = id;
    lane.detection_range_m = 150.0;
    x.lanes.push_back(lane);
  }
  return x;
}

// Cycles of lane `lane` drawn from the queuing model under the true FD, with
// saturation flows scattered around the true triangular capacity, moving
// vehicles v_n L / u in the range once the queue has cleared, and GP noise.
// `heavy` is the share of cycles whose queue passes the detection range.
std::vector<LaneCycle> DrawCycles(int lane, const FundamentalDiagram& truth,
                                  int n, double heavy, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double L = 150.0, cap = L * truth.jam_density_veh_m();
  const double w = L / truth.starting_wave_time_s, u = truth.free_speed_m_s;
  const double q = u * w * truth.jam_density_veh_m() / (u + w);
  const GpKernelOptions gp;
  std::vector<LaneCycle> out;
  for (int k = 0; k < n; ++k) {
    LaneCycle c;
    c.lane = lane;
    c.start_s = 100.0 * k;
    c.red_s = 50 + 20 * uni(rng);
    c.green_s = 100 - c.red_s;
    c.flow_complete = true;
    Theta th;
    th.v_s = q + 0.02 * normal(rng);
    const bool spill = uni(rng) < heavy;
    th.v_n = spill ? 0.3 + 0.1 * uni(rng) : 0.05 + 0.15 * uni(rng);
    th.xi0 = spill ? cap * (0.6 + 0.4 * uni(rng)) : 2.0 * uni(rng);
    c.cycle_flow_veh = DischargedFlow(th, c.red_s, c.green_s);
    const QueueModel m(
        {c.red_s, c.green_s, c.cycle_flow_veh, cap, truth.starting_wave_time_s},
        th);
    for (double t = 2.5; t < 100; t += 5) c.t_s.push_back(t);
    const GpFactor f(c.t_s, gp);
    Eigen::VectorXd z(c.t_s.size());
    for (int i = 0; i < z.size(); ++i) z[i] = normal(rng);
    const Eigen::VectorXd e = f.cholesky() * z;
    // Moving vehicles from when the last queued one has left the range.
    const double free_from = c.red_s + m.tau() + L / u;
    for (size_t i = 0; i < c.t_s.size(); ++i) {
      double x = m.Count(c.t_s[i]);
      if (m.tau() < c.green_s && c.t_s[i] >= free_from) x += th.v_n * L / u;
      c.count_veh.push_back(std::max(0.0, x + e[i]));
    }
    out.push_back(c);
  }
  return out;
}

FdCalibrationOptions FastOptions() {
  FdCalibrationOptions o;
  o.bootstrap = 30;
  o.threads = 1;
  return o;
}

TEST(FdCalibrationTest, RecoversTheFundamentalDiagramOfModelData) {
  const Intersection x = TwoLanes();
  const FundamentalDiagram truth{7.0, 30.0, 11.0};  // prior 7.5, 25, 13.9
  std::vector<LaneCycle> cycles = DrawCycles(0, truth, 200, 0.4, 7);
  const FdCalibrationResult r =
      CalibrateFundamentalDiagrams(x, cycles, FastOptions());
  ASSERT_EQ(r.lanes.size(), 2u);
  const LaneFdCalibration& a = r.lanes[0];
  EXPECT_EQ(a.cycles, 200);
  EXPECT_TRUE(a.jam_spacing_m.calibrated);
  EXPECT_TRUE(a.starting_wave_time_s.calibrated);
  EXPECT_TRUE(a.free_speed_m_s.calibrated);
  EXPECT_NEAR(a.jam_spacing_m.value, 7.0, 0.2);
  EXPECT_NEAR(a.starting_wave_time_s.value, 30.0, 2.5);
  // u is weakly identified: the thetas it leans on are fitted by a model
  // without moving vehicles (measured 8.2 m/s against 11).
  EXPECT_NEAR(a.free_speed_m_s.value, 11.0, 0.3 * 11.0);
  EXPECT_LT(a.count_rmse, a.count_rmse_prior);
  EXPECT_LT(a.objective, a.objective_prior);
  for (const FdParameterEstimate* e :
       {&a.jam_spacing_m, &a.starting_wave_time_s, &a.free_speed_m_s}) {
    EXPECT_GT(e->sd, 0.0);
    EXPECT_EQ(e->status, FdParameterStatus::kIdentified);
    // The interval holds its own estimate.
    EXPECT_LE(e->lo90, e->value);
    EXPECT_GE(e->hi90, e->value);
    EXPECT_LT(e->lo90, e->hi90);
  }
  EXPECT_EQ(r.summary.nlopt_failures, 0);
  // Lane B has no cycles: everything stays at the prior.
  EXPECT_EQ(r.lanes[1].cycles, 0);
  EXPECT_FALSE(r.lanes[1].jam_spacing_m.calibrated);
  EXPECT_DOUBLE_EQ(r.lanes[1].fd.jam_spacing_m, 7.5);
}

TEST(FdCalibrationTest, KeepsJamSpacingWhenNoQueueReachesTheRangeEnd) {
  const Intersection x = TwoLanes();
  const FundamentalDiagram truth{7.0, 30.0, 11.0};
  const std::vector<LaneCycle> cycles = DrawCycles(0, truth, 120, 0.0, 3);
  const FdCalibrationResult r =
      CalibrateFundamentalDiagrams(x, cycles, FastOptions());
  const LaneFdCalibration& a = r.lanes[0];
  EXPECT_LT(a.cap_cycles, 10);
  EXPECT_FALSE(a.jam_spacing_m.calibrated);
  EXPECT_FALSE(a.starting_wave_time_s.calibrated);
  EXPECT_DOUBLE_EQ(a.fd.jam_spacing_m, 7.5);
  EXPECT_TRUE(std::isnan(a.jam_spacing_m.sd));
  EXPECT_NE(a.note.find("jam spacing and t^S kept"), std::string::npos);
  EXPECT_TRUE(a.free_speed_m_s.calibrated);
}

TEST(FdCalibrationTest, SameResultWithOneAndTwoThreads) {
  const Intersection x = TwoLanes();
  std::vector<LaneCycle> cycles = DrawCycles(0, {7.0, 30.0, 11.0}, 80, 0.4, 5);
  for (LaneCycle c : DrawCycles(1, {8.0, 22.0, 15.0}, 80, 0.4, 6)) {
    cycles.push_back(c);
  }
  FdCalibrationOptions o = FastOptions();
  o.bootstrap = 10;
  const FdCalibrationResult one = CalibrateFundamentalDiagrams(x, cycles, o);
  o.threads = 2;
  const FdCalibrationResult two = CalibrateFundamentalDiagrams(x, cycles, o);
  for (int l = 0; l < 2; ++l) {
    EXPECT_EQ(one.lanes[l].fd.jam_spacing_m, two.lanes[l].fd.jam_spacing_m);
    EXPECT_EQ(one.lanes[l].fd.starting_wave_time_s,
              two.lanes[l].fd.starting_wave_time_s);
    EXPECT_EQ(one.lanes[l].fd.free_speed_m_s, two.lanes[l].fd.free_speed_m_s);
    EXPECT_EQ(one.lanes[l].jam_spacing_m.hi90, two.lanes[l].jam_spacing_m.hi90);
  }
}

// Data generated with a free speed below the search range: the fit runs
// into the bound, which is reported as such, not as a calibration; the free
// speed stays at the bound, where the jam spacing and t^S were fitted.
TEST(FdCalibrationTest, ABoundHitIsNotACalibration) {
  const Intersection x = TwoLanes();
  const FundamentalDiagram truth{7.0, 30.0, 4.0};
  const std::vector<LaneCycle> cycles = DrawCycles(0, truth, 150, 0.4, 11);
  FdCalibrationOptions o = FastOptions();
  o.free_speed_min_m_s = 9.0;
  const FdCalibrationResult r = CalibrateFundamentalDiagrams(x, cycles, o);
  const LaneFdCalibration& a = r.lanes[0];
  EXPECT_EQ(a.free_speed_m_s.status, FdParameterStatus::kAtBound);
  EXPECT_FALSE(a.free_speed_m_s.calibrated);
  EXPECT_NEAR(a.fd.free_speed_m_s, 9.0, 0.25);
  EXPECT_NEAR(a.free_speed_m_s.fitted, 9.0, 0.25);
  EXPECT_TRUE(a.jam_spacing_m.calibrated);
  EXPECT_TRUE(std::isnan(a.free_speed_m_s.lo90));
  EXPECT_NE(a.note.find("at_bound: free speed"), std::string::npos) << a.note;
  EXPECT_EQ(r.summary.calibrated_free_speed, 0);
}

// Count noise alone, no queue reaching the range's end and a lane the prior
// already describes: there is nothing to gain, and a fit that does not lower
// the prior's misfit keeps the prior.
TEST(FdCalibrationTest, NoGainKeepsThePrior) {
  const Intersection x = TwoLanes();
  const FundamentalDiagram prior{7.5, 25.0, 13.9};
  const std::vector<LaneCycle> cycles = DrawCycles(0, prior, 100, 0.4, 13);
  const FdCalibrationResult r =
      CalibrateFundamentalDiagrams(x, cycles, FastOptions());
  const LaneFdCalibration& a = r.lanes[0];
  for (const FdParameterEstimate* e :
       {&a.jam_spacing_m, &a.starting_wave_time_s, &a.free_speed_m_s}) {
    if (e->calibrated) {
      // Identified near the truth, and only with a lower misfit.
      EXPECT_LT(a.objective, a.objective_prior);
      EXPECT_NEAR(e->value, e->prior, 0.3 * e->prior);
    } else {
      EXPECT_DOUBLE_EQ(e->value, e->prior);
    }
  }
  EXPECT_LE(a.objective, a.objective_prior);
}

TEST(FdCalibrationOptionsTest, ValidateNamesTheField) {
  FdCalibrationOptions o;
  o.wave_speed_max_m_s = 1.0;  // below the minimum
  try {
    o.Validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "wave_speed_min_m_s");
  }
  o = FdCalibrationOptions();
  o.rounds = 0;
  EXPECT_THROW(o.Validate(), OptionError);
}

}  // namespace
}  // namespace d2tsc
