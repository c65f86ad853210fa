#include "sumo/signal_controller.h"

#include <gtest/gtest.h>

#include <numeric>
#include <random>

#include "estimation/io/input_error.h"
#include "estimation/io/test_files.h"
#include "estimation/validation/synthetic_data.h"

namespace d2tsc {
namespace {

double Total(const Intersection& x, const TimingPlan& p) {
  return std::accumulate(p.green_s.begin(), p.green_s.end(), 0.0) +
         x.phases_per_cycle() * (x.limits.yellow_s + x.limits.all_red_s);
}

TEST(SignalControllerTest, EveryPlanIsFeasible) {
  const Intersection x = FourArmIntersection();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  ControllerOptions o;
  o.time_of_day_plans = {{0, 80, {1, 1, 1, 1}},
                         {7 * 3600.0, 150, {4, 1, 3, 0}}};
  for (const char* kind :
       {"fixed", "webster", "balance", "max-pressure", "tod"}) {
    auto c = MakeController(kind, x, o);
    for (int k = 0; k < 500; ++k) {
      CoarseState s;
      s.phase_order = k % 2;
      // From empty to far beyond capacity.
      const double level = u(rng) * u(rng) * 400;
      for (size_t l = 0; l < x.lanes.size(); ++l) {
        s.flow_veh.push_back(level * u(rng));
        s.mean_count_veh.push_back(level / 20 * u(rng));
      }
      s.time_s = 86400 * u(rng);
      s.last_cycle_s = 60 + 120 * u(rng);
      const TimingPlan p = c->NextPlan(s);
      EXPECT_GE(p.cycle_s, x.limits.min_cycle_s) << kind;
      EXPECT_LE(p.cycle_s, x.limits.max_cycle_s) << kind;
      EXPECT_DOUBLE_EQ(Total(x, p), p.cycle_s) << kind;
      for (double g : p.green_s) {
        EXPECT_GE(g, x.limits.min_green_s) << kind;
        EXPECT_EQ(g, std::round(g)) << kind;
      }
    }
  }
}

TEST(SignalControllerTest, WebsterCycleByHand) {
  // Critical flow ratios 0.2, 0.1, 0.15, 0.05 (Y = 0.5), lost time 4 x 5 s:
  // C0 = (1.5 * 20 + 5) / (1 - 0.5) = 70 s; effective green 50 s shared by y
  // above the 10-s minimums: 10 + 10 * (0.4, 0.2, 0.3, 0.1).
  const Intersection x = FourArmIntersection();
  auto c = MakeController("webster", x, ControllerOptions{});
  CoarseState s;
  s.phase_order = 0;  // NS_T, NS_L, EW_T, EW_L
  s.flow_veh.assign(x.lanes.size(), 0.0);
  const double ratio[] = {0.2, 0.1, 0.15, 0.05};
  const PhaseOrder& o = x.phase_orders[0];
  for (int p = 0; p < 4; ++p)
    s.flow_veh[x.phases[o.phases[p]].lanes[0]] = ratio[p] * 0.5 * 300;
  const TimingPlan plan = c->NextPlan(s);
  EXPECT_DOUBLE_EQ(plan.cycle_s, 70);
  EXPECT_EQ(plan.green_s, (std::vector<double>{14, 12, 13, 11}));
  // 2.5 s of start-up lost per phase: L = 30 s, C0 = (45 + 5) / 0.5 = 100.
  ControllerOptions lost;
  lost.startup_lost_s = 2.5;
  EXPECT_DOUBLE_EQ(MakeController("webster", x, lost)->NextPlan(s).cycle_s,
                   100);
  // A lower saturation flow raises the flow ratios: y = 0.25, 0.125, 0.1875,
  // 0.0625 at 0.4 veh/s, Y = 0.625, C0 = 35 / 0.375 = 93.3 -> 93 s.
  ControllerOptions slow;
  slow.saturation_flow_veh_s = 0.4;
  EXPECT_DOUBLE_EQ(MakeController("webster", x, slow)->NextPlan(s).cycle_s, 93);
}

TEST(SignalControllerTest, BalanceMovesTheCycleByBoundedSteps) {
  const Intersection x = FourArmIntersection();
  ControllerOptions o;
  auto c = MakeController("balance", x, o);
  CoarseState s;
  s.phase_order = 0;
  s.last_cycle_s = 100;
  s.last_green_s = {20, 20, 20, 20};
  // 20 s of green in 100 s at 0.5 veh/s passes 30 vehicles per 300 s.
  s.flow_veh.assign(x.lanes.size(), 29.0);  // DS 0.97 > 0.9: longer
  s.max_count_veh.assign(x.lanes.size(), 5.0);
  EXPECT_DOUBLE_EQ(c->NextPlan(s).cycle_s, 110);
  s.flow_veh.assign(x.lanes.size(), 6.0);  // DS 0.2: shorter
  EXPECT_DOUBLE_EQ(c->NextPlan(s).cycle_s, 90);
  s.flow_veh.assign(x.lanes.size(), 24.0);  // DS 0.8: keep
  EXPECT_DOUBLE_EQ(c->NextPlan(s).cycle_s, 100);
  // A queue filling the camera range counts as saturated.
  s.max_count_veh.assign(x.lanes.size(), 20.0);
  EXPECT_DOUBLE_EQ(c->NextPlan(s).cycle_s, 110);
}

TEST(SignalControllerTest, TheSitesMaximumCycleCapsWebsterAndBalance) {
  const Intersection x = FourArmIntersection();
  ControllerOptions o;
  o.max_cycle_s = 120;
  CoarseState s;
  s.phase_order = 0;
  s.last_cycle_s = 115;
  s.last_green_s = {20, 20, 20, 20};
  // Y = 4 x 0.3 > 0.95: Webster would run the intersection's 180 s.
  s.flow_veh.assign(x.lanes.size(), 0.3 * 0.5 * 300);
  s.max_count_veh.assign(x.lanes.size(), 20.0);
  EXPECT_DOUBLE_EQ(
      MakeController("webster", x, ControllerOptions{})->NextPlan(s).cycle_s,
      180);
  EXPECT_DOUBLE_EQ(MakeController("webster", x, o)->NextPlan(s).cycle_s, 120);
  // Y = 0.5 gives C0 = 70 s (WebsterCycleByHand), below the cap: unchanged.
  s.flow_veh.assign(x.lanes.size(), 0.125 * 0.5 * 300);
  EXPECT_DOUBLE_EQ(MakeController("webster", x, o)->NextPlan(s).cycle_s, 70);
  // Balance at saturation steps 115 -> 125, held at 120.
  s.flow_veh.assign(x.lanes.size(), 40.0);
  EXPECT_DOUBLE_EQ(
      MakeController("balance", x, ControllerOptions{})->NextPlan(s).cycle_s,
      125);
  EXPECT_DOUBLE_EQ(MakeController("balance", x, o)->NextPlan(s).cycle_s, 120);
  // A cap above the intersection's limit is the limit.
  o.max_cycle_s = 500;
  EXPECT_DOUBLE_EQ(MakeController("webster", x, o)->NextPlan(s).cycle_s, 180);
  o.max_cycle_s = -1;
  try {
    MakeController("webster", x, o);
    ADD_FAILURE() << "a negative max_cycle_s was accepted";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("max_cycle_s"), std::string::npos)
        << e.what();
  }
}

TEST(SignalControllerTest, BalanceGivesMoreGreenToTheMoreSaturatedPhase) {
  const Intersection x = FourArmIntersection();
  auto c = MakeController("balance", x, ControllerOptions{});
  CoarseState s;
  s.phase_order = 0;
  s.last_cycle_s = 100;
  s.last_green_s = {20, 20, 20, 20};
  s.flow_veh.assign(x.lanes.size(), 12.0);
  s.max_count_veh.assign(x.lanes.size(), 5.0);
  for (int l : x.phases[x.phase_orders[0].phases[0]].lanes)
    s.flow_veh[l] = 27.0;
  const TimingPlan p = c->NextPlan(s);
  EXPECT_GT(p.green_s[0], p.green_s[1] + 5);
}

TEST(SignalControllerTest, MaxPressureSharesTheCycleByQueues) {
  // Cycle 120 s, lost time 4 x 5 s: 100 s of green, 60 s above the 10-s
  // minimums. Queues (summed over each phase's lanes) 6, 3, 0, 3 share it
  // 30/15/0/15: greens 40, 25, 10, 25.
  const Intersection x = FourArmIntersection();
  auto c = MakeController("max-pressure", x, ControllerOptions{});
  CoarseState s;
  s.phase_order = 0;
  s.flow_veh.assign(x.lanes.size(), 0.0);
  s.mean_count_veh.assign(x.lanes.size(), 0.0);
  const double queue[] = {6, 3, 0, 3};
  const PhaseOrder& order = x.phase_orders[0];
  for (int p = 0; p < 4; ++p) {
    const std::vector<int>& lanes = x.phases[order.phases[p]].lanes;
    for (int l : lanes) s.mean_count_veh[l] = queue[p] / lanes.size();
  }
  const TimingPlan plan = c->NextPlan(s);
  EXPECT_DOUBLE_EQ(plan.cycle_s, 120);
  EXPECT_EQ(plan.green_s, (std::vector<double>{40, 25, 10, 25}));
  // No queue anywhere: equal greens.
  s.mean_count_veh.assign(x.lanes.size(), 0.0);
  EXPECT_EQ(c->NextPlan(s).green_s, (std::vector<double>{25, 25, 25, 25}));
  // max-pressure-tod: the same splits on the plan table's cycle of the
  // period, 80 s from 7 h: 60 s of green, 20 above the minimums.
  ControllerOptions o;
  o.time_of_day_plans = {{0, 150, {1, 1, 1, 1}},
                         {7 * 3600.0, 80, {1, 1, 1, 1}}};
  auto t = MakeController("max-pressure-tod", x, o);
  s.time_s = 8 * 3600;
  for (int p = 0; p < 4; ++p) {
    const std::vector<int>& lanes = x.phases[order.phases[p]].lanes;
    for (int l : lanes) s.mean_count_veh[l] = queue[p] / lanes.size();
  }
  const TimingPlan short_plan = t->NextPlan(s);
  EXPECT_DOUBLE_EQ(short_plan.cycle_s, 80);
  EXPECT_EQ(short_plan.green_s, (std::vector<double>{20, 15, 10, 15}));
  s.time_s = 3600;
  EXPECT_DOUBLE_EQ(t->NextPlan(s).cycle_s, 150);
  EXPECT_THROW(MakeController("max-pressure-tod", x, ControllerOptions{}),
               OptionError);
}

TEST(SignalControllerTest, TimeOfDayRunsThePlanOfThePeriod) {
  const Intersection x = FourArmIntersection();
  const std::string path =
      d2tsc::testing::WriteFile(d2tsc::testing::ScratchDir(), "plans.csv",
                                "begin_h,cycle_s,NS_T,NS_L,EW_T,EW_L\n"
                                "0,80,1,1,1,1\n"
                                "6.5,140,3,1,1,1\n"
                                "19,100,1,1,1,1\n");
  ControllerOptions o;
  o.time_of_day_plans = ReadTimeOfDayPlans(path, x);
  auto c = MakeController("tod", x, o);
  CoarseState s;
  s.phase_order = 0;
  s.time_s = 6.5 * 3600 - 300;  // the interval before the AM plan
  EXPECT_DOUBLE_EQ(c->NextPlan(s).cycle_s, 80);
  s.time_s = 6.5 * 3600;
  // 140 - 20 lost = 120 s, 80 above the minimums shared 3:1:1:1.
  EXPECT_EQ(c->NextPlan(s).green_s, (std::vector<double>{50, 23, 23, 24}));
  // The weights follow the phase, not the position: in the lead order NS_L
  // runs first and NS_T second.
  s.phase_order = 1;
  EXPECT_EQ(c->NextPlan(s).green_s, (std::vector<double>{23, 50, 23, 24}));
  s.phase_order = 0;
  s.time_s = 23.9 * 3600;
  EXPECT_DOUBLE_EQ(c->NextPlan(s).cycle_s, 100);
  s.time_s = 86400 + 3600;  // past midnight: the night plan again
  EXPECT_DOUBLE_EQ(c->NextPlan(s).cycle_s, 80);
  EXPECT_THROW(MakeController("tod", x, ControllerOptions{}), OptionError);
}

TEST(SignalControllerTest, TimeOfDayPlansNameTheBadField) {
  const std::string dir = d2tsc::testing::ScratchDir();
  const Intersection x = ParseIntersection(d2tsc::testing::kTwoLaneJson, "x");
  auto error = [&](const std::string& rows) {
    const std::string path = d2tsc::testing::WriteFile(
        dir, "bad_plans.csv", "begin_h,cycle_s,P1,P2\n" + rows);
    try {
      ReadTimeOfDayPlans(path, x);
    } catch (const InputError& e) {
      return "line " + std::to_string(e.line()) + ": " + e.what();
    }
    return std::string("no error");
  };
  EXPECT_NE(error("1,80,1,1\n").find("begin at 0"), std::string::npos);
  const std::string order = error("0,80,1,1\n7,90,1,1\n6,90,1,1\n");
  EXPECT_EQ(order.rfind("line 4: ", 0), 0u) << order;
  EXPECT_NE(order.find("begin_h"), std::string::npos) << order;
  EXPECT_NE(error("0,80,1,-1\n").find("P2"), std::string::npos);
  EXPECT_NE(error("0,0,1,1\n").find("cycle_s"), std::string::npos);
  EXPECT_NE(error("").find("no plan"), std::string::npos);
  EXPECT_NE(error("0,80,1,1\n").find("no error"), std::string::npos);
  // Columns for other phases than the intersection's: the header tells.
  const std::string path = d2tsc::testing::WriteFile(
      dir, "other.csv", "begin_h,cycle_s,P1,P3\n0,80,1,1\n");
  EXPECT_THROW(ReadTimeOfDayPlans(path, x), InputError);
}

TEST(SignalControllerTest, UnknownKindNamesTheOption) {
  EXPECT_THROW(
      MakeController("scoot", FourArmIntersection(), ControllerOptions{}),
      std::invalid_argument);
}

}  // namespace
}  // namespace d2tsc
