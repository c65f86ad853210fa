#include "estimation/inference/newell_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "estimation/inference/test_newell_lane.h"
#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

LaneCycle Cycle(double start, double red, double green, double flow,
                double last_count) {
  LaneCycle c;
  c.start_s = start;
  c.red_s = red;
  c.green_s = green;
  c.prev_green_s = green;
  c.cycle_flow_veh = flow;
  c.flow_complete = true;
  c.t_s = {5.0, c.cycle_s() - 1.0};
  c.count_veh = {1.0, last_count};
  return c;
}

// Cleared cycles give the demand; a saturated stretch (the last count at
// the cap) takes it by linear interpolation in time.
TEST(LaneDemandTest, InterpolatesAcrossSaturatedCycles) {
  Lane lane;  // N_cap = 20
  std::vector<LaneCycle> cycles = {
      Cycle(0, 60, 40, 10, 1),     // 0.1 veh/s, cleared
      Cycle(100, 60, 40, 30, 20),  // saturated
      Cycle(200, 60, 40, 30, 20),  // saturated
      Cycle(300, 60, 40, 20, 2)};  // 0.2 veh/s, cleared
  NewellOptions o;
  o.demand_window_s = 50.0;  // each cleared cycle on its own
  const std::vector<double> d = LaneDemand(cycles, {0, 1, 2, 3}, lane, o);
  ASSERT_EQ(d.size(), 4u);
  EXPECT_NEAR(d[0], 0.1, 1e-12);
  EXPECT_NEAR(d[1], 0.1 + 0.1 / 3.0, 1e-12);
  EXPECT_NEAR(d[2], 0.1 + 0.2 / 3.0, 1e-12);
  EXPECT_NEAR(d[3], 0.2, 1e-12);
  // A wide window averages the cleared cycles, weighted by distance.
  o.demand_window_s = 400.0;
  const std::vector<double> w = LaneDemand(cycles, {0, 1, 2, 3}, lane, o);
  EXPECT_GT(w[0], 0.1);
  EXPECT_LT(w[3], 0.2);
}

// Counts drawn from the Newell model for a run of cycles whose queue is
// carried from one to the next (the second cycle starts with a residual
// the counts see): the fit recovers the residual, the queue and the delay.
TEST(NewellFitTest, RecoversACarriedResidualQueue) {
  Lane lane;
  lane.fd.free_speed_m_s = 13.9;
  NewellOptions o;
  const NewellLane nl = NewellLaneOf(lane, o.halt_time_s);
  const double thetas[3][2] = {{0.12, 0.45}, {0.30, 0.45}, {0.10, 0.45}};
  std::vector<LaneCycle> cycles;
  std::vector<NewellQueueDelay> truth;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.3);
  double r0 = 0.0, prev_departures = NAN, start = 0.0;
  for (const auto& th : thetas) {
    LaneCycle c;
    c.lane = 0;
    c.start_s = start;
    c.red_s = 70;
    c.green_s = 30;
    c.prev_green_s = 30;
    c.flow_complete = true;
    const NewellModel m(nl, {70, 30, 30, prev_departures}, {th[0], th[1], r0});
    const NewellQueueDelay qd = m.QueueDelay();
    for (double t = 2.5; t < 100; t += 5) {
      c.t_s.push_back(t);
      c.count_veh.push_back(std::max(0.0, std::round(m.Count(t) + noise(rng))));
    }
    c.cycle_flow_veh = qd.departures_veh;
    cycles.push_back(c);
    truth.push_back(qd);
    prev_departures = qd.departures_veh;
    r0 = qd.end_residual_veh;
    start += 100;
  }
  ASSERT_GT(truth[1].end_residual_veh, 2.0);  // the second leaves a queue
  GpKernelOptions k;
  k.shape = GpKernelShape::kExponential;
  k.h0 = 0.1;
  k.eta = 0.3;
  const GpFactor f(cycles[0].t_s, k);
  const std::vector<const GpFactor*> factors = {&f, &f, &f};
  std::vector<LaneCycleEstimate> e(3);
  FitNewellLane(cycles, {0, 1, 2}, lane, factors, LaneCycleFitOptions{}, o,
                NewellFitMethod{}, 5, &e);
  for (int c = 0; c < 3; ++c) {
    ASSERT_EQ(e[c].status, FitStatus::kOk);
    EXPECT_NEAR(e[c].max_queue_m.q50, truth[c].max_queue_m,
                0.1 * truth[c].max_queue_m + 5.0)
        << c;
    // Within 15% where the posterior is narrow; where it is wide (the
    // third cycle starts from the queue the second left: a delay sd of
    // about 340 veh s, 18% of the truth) within 1.5 of its sd, and the
    // truth inside the 90% interval. (The sampler's Monte Carlo error on
    // the mean is about 15 veh s there: 0.15 x truth alone had been met
    // by 15 veh s, a seed's luck.)
    EXPECT_NEAR(
        e[c].delay_veh_s.mean, truth[c].delay_veh_s,
        std::max(0.15 * truth[c].delay_veh_s + 20.0, 1.5 * e[c].delay_veh_s.sd))
        << c;
    EXPECT_GE(truth[c].delay_veh_s, e[c].delay_veh_s.q05) << c;
    EXPECT_LE(truth[c].delay_veh_s, e[c].delay_veh_s.q95) << c;
  }
  // The residual the second cycle left is the third's r_0.
  EXPECT_NEAR(e[2].xi0.mean, truth[1].end_residual_veh,
              0.2 * truth[1].end_residual_veh + 1.0);
  EXPECT_LT(e[0].xi0.mean, 1.0);  // the first starts empty
}

// A jammed lane (demand past capacity for a stretch): where the first run's
// diagnostics fail the chains run on, and then pass.
TEST(NewellFitTest, ChainsRunOnWhereDiagnosticsFail) {
  const testing::NewellLaneDay day;
  const std::vector<const GpFactor*> factors(day.cycles.size(),
                                             day.factor.get());
  auto fit = [&](int retries, int* rerun) {
    LaneCycleFitOptions o;
    o.sampler.copula_retries = retries;
    std::vector<LaneCycleEstimate> e(day.cycles.size());
    FitNewellLane(day.cycles, day.ids, day.lane, factors, o, NewellOptions{},
                  NewellFitMethod{}, 3, &e);
    int pass = 0;
    *rerun = 0;
    for (const LaneCycleEstimate& x : e) {
      EXPECT_EQ(x.status, FitStatus::kOk);
      EXPECT_LE(x.sampler_attempts, 1 + retries);
      *rerun += x.sampler_attempts > 1;
      const bool ok = x.rhat_max <= o.rhat_threshold && x.ess_min >= o.min_ess;
      // The flags say what the diagnostics say.
      EXPECT_EQ(ok, !(x.flags & (kFlagRhat | kFlagLowEss)));
      pass += ok;
    }
    return pass / static_cast<double>(e.size());
  };
  int rerun_none = 0, rerun = 0;
  const double without = fit(0, &rerun_none);
  const double with = fit(2, &rerun);
  EXPECT_EQ(rerun_none, 0);
  EXPECT_GT(rerun, 0);
  EXPECT_LT(without, 0.95);  // the jams defeat a first run
  EXPECT_GE(with, 0.975);
}

// The first attempt's early look (SamplerOptions::copula_early_kept): a
// lane-cycle whose diagnostics pass on the draws so far ends there, its
// summary that of those draws; the rest run all their kept draws (and on
// where those fail). The posterior is the same to its Monte Carlo error.
TEST(NewellFitTest, AnEarlyLookEndsTheAttemptsThatPassIt) {
  const testing::NewellLaneDay day;
  const std::vector<const GpFactor*> factors(day.cycles.size(),
                                             day.factor.get());
  auto fit = [&](int early_kept) {
    LaneCycleFitOptions o;
    o.sampler.copula_early_kept = early_kept;
    std::vector<LaneCycleEstimate> e(day.cycles.size());
    FitNewellLane(day.cycles, day.ids, day.lane, factors, o, NewellOptions{},
                  NewellFitMethod{}, 3, &e);
    return e;
  };
  const LaneCycleFitOptions o;
  const int chains = o.sampler.chains, early = o.sampler.copula_early_kept;
  const int kept = o.sampler.copula_kept_iterations();
  const std::vector<LaneCycleEstimate> looked = fit(early), full = fit(0);
  int stopped = 0;
  double shift = 0.0;
  for (size_t c = 0; c < looked.size(); ++c) {
    const LaneCycleEstimate& x = looked[c];
    ASSERT_EQ(x.status, FitStatus::kOk);
    ASSERT_EQ(full[c].status, FitStatus::kOk);
    EXPECT_GE(full[c].draws, chains * kept);
    if (x.draws == chains * early) {
      ++stopped;
      EXPECT_EQ(x.sampler_attempts, 1);
      EXPECT_FALSE(x.provisional);
      EXPECT_LE(x.rhat_max, o.rhat_threshold);
      EXPECT_GE(x.ess_min, o.min_ess);
      EXPECT_FALSE(x.flags & (kFlagRhat | kFlagLowEss));
    } else {
      EXPECT_GE(x.draws, chains * kept);
    }
    shift += std::abs(x.delay_veh_s.mean - full[c].delay_veh_s.mean) /
             std::max(full[c].delay_veh_s.sd, 1e-6) / looked.size();
  }
  std::printf("early look: %d of %zu stopped; mean |delay shift| %.3f sd\n",
              stopped, looked.size(), shift);
  // Most of these cycles clear quietly and pass early; the jams do not.
  EXPECT_GT(stopped, static_cast<int>(looked.size()) / 3);
  EXPECT_LT(stopped, static_cast<int>(looked.size()));
  EXPECT_LT(shift, 0.2) << "mean |delay shift| in posterior sds";
}

// The chains' shear along the departures (NewellOptions::shear_to_departures)
// changes their path, not the posterior: on a lane of model cycles, most of
// which clear with about ten vehicles, the posterior means with and without
// it agree to their Monte Carlo error, and the draws differ where it
// applied.
TEST(NewellFitTest, TheShearAlongTheDeparturesKeepsThePosterior) {
  const testing::NewellLaneDay day;
  const std::vector<const GpFactor*> factors(day.cycles.size(),
                                             day.factor.get());
  auto fit = [&](bool shear) {
    NewellOptions priors;
    priors.shear_to_departures = shear;
    std::vector<LaneCycleEstimate> e(day.cycles.size());
    FitNewellLane(day.cycles, day.ids, day.lane, factors, LaneCycleFitOptions{},
                  priors, NewellFitMethod{}, 3, &e);
    return e;
  };
  const std::vector<LaneCycleEstimate> off = fit(false), on = fit(true);
  int differ = 0;
  for (size_t c = 0; c < off.size(); ++c) {
    ASSERT_EQ(off[c].status, FitStatus::kOk);
    ASSERT_EQ(on[c].status, FitStatus::kOk);
    differ += on[c].v_n.mean != off[c].v_n.mean;
    auto near = [&](const PosteriorSummary& a, const PosteriorSummary& b,
                    const char* what) {
      // Two means, each within sd / sqrt(ESS) of the posterior's: their
      // difference within 4.5 x sd x sqrt(2 / ESS), ESS at least 400 where
      // the diagnostics passed (and 100 counted where they did not).
      const double ess =
          std::max(100.0, std::min(on[c].ess_min, off[c].ess_min));
      EXPECT_NEAR(a.mean, b.mean,
                  4.5 * std::max(a.sd, b.sd) * std::sqrt(2.0 / ess) + 1e-9)
          << what << " cycle " << c;
    };
    near(on[c].v_n, off[c].v_n, "v_n");
    near(on[c].xi0, off[c].xi0, "r_0");
    near(on[c].delay_veh_s, off[c].delay_veh_s, "delay");
    near(on[c].max_queue_m, off[c].max_queue_m, "max queue");
  }
  EXPECT_GE(differ, 20);  // the shear ran on the cycles that clear
}

TEST(NewellOptionsTest, NameTheBadField) {
  NewellOptions o;
  o.demand_saturated_share = 1.5;
  try {
    o.Validate();
    FAIL();
  } catch (const OptionError& err) {
    EXPECT_NE(std::string(err.what()).find("demand_saturated_share"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace d2tsc
