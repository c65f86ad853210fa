#include "estimation/inference/ceres_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "estimation/io/input_error.h"
#include "estimation/model/test_cycles.h"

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

// The tiny solver (sin-transformed bounds) and ceres::Solve (box bounds)
// minimise the same cost: on noisy model cycles they mostly reach the same
// optimum. Where the kinked model has several local optima each sometimes
// stops in a worse one, the tiny solver more often. Measured on these 200
// cycles: 172 agree within 0.01 in cost; tiny is worse by more than 0.1 in
// 15, full in 3.
TEST(CeresFitTest, TinyAndFullSolversMostlyAgree) {
  const Lane lane;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  int agree = 0, tiny_worse = 0;
  const int cycles = 200;
  for (int k = 0; k < cycles; ++k) {
    LaneCycle c;
    c.red_s = 50 + 5 * (k % 7);
    c.green_s = 30 + 5 * (k % 5);
    c.flow_complete = true;
    const int j = k % 20;
    const Theta truth{0.05 + 0.01 * j, 0.45 + 0.005 * j, 0.2 * j};
    c.cycle_flow_veh = DischargedFlow(truth, c.red_s, c.green_s);
    testing::SampleModelCounts(lane, truth, &c);
    for (double& y : c.count_veh) y += 0.7 * normal(rng);
    const GpFactor f(c.t_s, GpKernelOptions{});
    CeresFitOptions tiny, full;
    full.solver = CeresSolver::kFull;
    const CeresFitResult a = FitLaneCycleCeres(c, lane, f, {}, tiny);
    const CeresFitResult b = FitLaneCycleCeres(c, lane, f, {}, full);
    ASSERT_TRUE(a.usable && b.usable) << k;
    // The cost is a negative log-likelihood: 0.1 is a likelihood ratio of
    // 1.1, below what the data can tell apart.
    tiny_worse += a.cost > b.cost + 0.1;
    if (std::abs(a.cost - b.cost) < 0.01) {
      ++agree;
      EXPECT_NEAR(a.theta.v_n, b.theta.v_n, 0.02) << k;
      EXPECT_NEAR(a.theta.xi0, b.theta.xi0, 0.5) << k;
    }
  }
  EXPECT_GE(agree, 0.8 * cycles);
  EXPECT_LE(tiny_worse, 0.1 * cycles);
}

TEST(CeresFitTest, SolverNamesParseAndBadNamesNameTheField) {
  EXPECT_EQ(ParseCeresSolver("tiny"), CeresSolver::kTiny);
  EXPECT_EQ(ParseCeresSolver("full"), CeresSolver::kFull);
  EXPECT_STREQ(CeresSolverName(CeresSolver::kFull), "full");
  try {
    ParseCeresSolver("fast");
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "ceres_solver");
  }
  CeresFitOptions o;
  o.function_tolerance = 0;
  try {
    o.Validate();
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "function_tolerance");
  }
}

// The point estimate carries the queue-length flags of the sampled one
// (the interval calibration's classes rest on them): a jam at the link's
// end, and one just past the range that nearly cleared.
TEST(CeresFitTest, PointEstimatesCarryTheQueueFlags) {
  Lane lane;
  lane.detection_range_m = 100.0;
  lane.storage_m = 300.0;
  const LaneCycle c = testing::ModelCycle(lane, 60, 40, 10, {0.1, 0.5, 0});
  CeresFitResult fit;
  fit.usable = true;
  fit.theta = {0.1, 0.5, 0.0};
  const LaneCycleFitOptions o;
  auto flags = [&](double queue_m, double residual_veh, bool carries) {
    return CeresPointEstimate(
               c, lane, fit, o,
               [&](const Point3&) {
                 return DrawQuantities{queue_m, 1000.0, residual_veh, 10.0,
                                       true};
               },
               carries)
        .flags;
  };
  EXPECT_EQ(flags(295.0, 20.0, true), kFlagOversaturated | kFlagBeyondRange |
                                          kFlagLongQueue | kFlagAtStorage);
  EXPECT_EQ(flags(150.0, 3.0, true),
            kFlagOversaturated | kFlagBeyondRange | kFlagNearlyCleared);
  // The paper's model carries no residual: its 0 is not a small one.
  EXPECT_EQ(flags(150.0, 0.0, false), kFlagOversaturated | kFlagBeyondRange);
}

}  // namespace
}  // namespace d2tsc
