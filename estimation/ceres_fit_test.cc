#include "estimation/ceres_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "estimation/test_cycles.h"

namespace d2tsc {
namespace {

// Noise-free counts from the exact model: the smoothed fit must find theta
// (up to the smoothing) where the data identify it.
TEST(CeresFitTest, RecoversThetaFromNoiseFreeCounts) {
  const Lane lane;
  LaneCycle c;
  c.red_s = 80;
  c.green_s = 40;
  c.flow_complete = true;
  const Theta truth{0.15, 0.5, 3.0};
  c.cycle_flow_veh = DischargedFlow(truth, c.red_s, c.green_s);
  testing::SampleModelCounts(lane, truth, &c);
  const GpFactor f(c.t_s, GpKernelOptions{});
  CeresFitOptions o;
  o.smoothing_width = 0.01;
  const CeresFitResult r = FitLaneCycleCeres(c, lane, f, ParameterBounds{}, o);
  ASSERT_TRUE(r.usable) << r.termination;
  EXPECT_NEAR(r.theta.v_n, truth.v_n, 0.01);
  EXPECT_NEAR(r.theta.v_s, truth.v_s, 0.05);
  EXPECT_NEAR(r.theta.xi0, truth.xi0, 0.3);
  EXPECT_LT(r.cost, 0.05);
  EXPECT_GT(r.iterations, 0);
}

TEST(CeresFitTest, StaysInsideTheBounds) {
  const Lane lane;
  LaneCycle c;
  c.red_s = 60;
  c.green_s = 60;
  c.flow_complete = true;
  c.cycle_flow_veh = 30;
  for (double t = 2.5; t < c.cycle_s(); t += 5) {
    c.t_s.push_back(t);
    c.count_veh.push_back(25);  // above N_cap: no theta fits
  }
  const GpFactor f(c.t_s, GpKernelOptions{});
  const ParameterBounds b;
  const CeresFitResult r = FitLaneCycleCeres(c, lane, f, b, CeresFitOptions{});
  ASSERT_TRUE(r.usable);
  EXPECT_GE(r.theta.v_n, 0);
  EXPECT_LE(r.theta.v_n, b.v_n_max_veh_s);
  EXPECT_GT(r.theta.v_s, r.theta.v_n);
  EXPECT_LE(r.theta.xi0, lane.capacity_veh() + 1e-9);
}

}  // namespace
}  // namespace d2tsc
