#include "estimation/inference/lane_cycle_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "estimation/model/shockwave.h"
#include "estimation/model/test_cycles.h"

namespace d2tsc {
namespace {

struct SyntheticCycle {
  LaneCycle cycle;
  Theta truth;
};

// A cycle drawn exactly from the model: theta from the uniform prior box,
// x^f independent of theta, counts = xi_t(theta) + GP noise (not rounded), so
// the posterior is calibrated and its intervals should cover at their level.
SyntheticCycle Draw(std::mt19937_64& rng, const Lane& lane,
                    const ParameterBounds& b, const GpKernelOptions& gp) {
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> normal;
  SyntheticCycle s;
  LaneCycle& c = s.cycle;
  c.red_s = 5 * std::floor(60 + 60 * u(rng)) / 5;
  c.green_s = 120 + 60 * u(rng) - c.red_s;
  c.flow_complete = true;
  c.cycle_flow_veh = 2 + 18 * u(rng);
  do {
    s.truth = {b.v_n_max_veh_s * u(rng),
               b.v_s_min_veh_s + (b.v_s_max_veh_s - b.v_s_min_veh_s) * u(rng),
               lane.capacity_veh() * u(rng)};
  } while (!(s.truth.v_n < s.truth.v_s));
  testing::SampleModelCounts(lane, s.truth, &c);
  const GpFactor f(c.t_s, gp);
  Eigen::VectorXd z(c.t_s.size());
  for (int i = 0; i < z.size(); ++i) z[i] = normal(rng);
  const Eigen::VectorXd e = f.cholesky() * z;
  for (size_t i = 0; i < c.t_s.size(); ++i) c.count_veh[i] += e[i];
  return s;
}

bool Covers(const PosteriorSummary& s, double truth) {
  return s.q05 <= truth && truth <= s.q95;
}

TEST(LaneCycleFitTest, NinetyPercentIntervalsCoverTheTruth) {
  const Lane lane;
  const LaneCycleFitOptions o;
  const GpKernelOptions gp;
  std::mt19937_64 rng(2024);
  const int cycles = 200;
  int cover[4] = {0, 0, 0, 0};
  for (int k = 0; k < cycles; ++k) {
    const SyntheticCycle s = Draw(rng, lane, o.bounds, gp);
    ASSERT_GE(s.cycle.t_s.size(), 24u);
    ASSERT_LE(s.cycle.t_s.size(), 36u);
    const GpFactor f(s.cycle.t_s, gp);
    const LaneCycleEstimate e = FitLaneCycle(s.cycle, lane, f, o, k);
    ASSERT_EQ(e.status, FitStatus::kOk);
    const double delay =
        ShockwaveQueueDelay(s.truth, s.cycle.red_s, s.cycle.cycle_s(), lane)
            .delay_veh_s;
    cover[0] += Covers(e.v_n, s.truth.v_n);
    cover[1] += Covers(e.v_s, s.truth.v_s);
    cover[2] += Covers(e.xi0, s.truth.xi0);
    cover[3] += Covers(e.delay_veh_s, delay);
  }
  const char* names[] = {"v_n", "v_s", "xi0", "delay"};
  for (int q = 0; q < 4; ++q) {
    const double share = static_cast<double>(cover[q]) / cycles;
    EXPECT_GE(share, 0.80) << names[q];
    EXPECT_LE(share, 0.97) << names[q];
  }
}

TEST(LaneCycleFitTest, RhatFlagsShortChainsStartedFarApart) {
  const Lane lane;
  std::mt19937_64 rng(7);
  const GpKernelOptions gp;
  LaneCycleFitOptions o;
  const SyntheticCycle s = Draw(rng, lane, o.bounds, gp);
  const GpFactor f(s.cycle.t_s, gp);
  o.sampler.iterations = 40;
  o.sampler.warmup_fraction = 0.0;
  o.sampler.adapt = false;
  o.sampler.global_proposal_probability = 0.0;
  o.sampler.initial_step_fraction = 0.002;
  const CycleLikelihood target(s.cycle, lane, f);
  const Box box = ThetaBox(lane, o.bounds);
  const Point3 starts[4] = {
      {0.01, 0.2, 1}, {0.5, 0.95, 19}, {0.05, 0.9, 10}, {0.3, 0.4, 2}};
  std::vector<ChainOutput> chains;
  for (int c = 0; c < 4; ++c)
    chains.push_back(RunChain(target, box, o.sampler, 11 + c, &starts[c]));
  const LaneCycleEstimate bad = SummarizeLaneCycle(s.cycle, lane, chains, o);
  EXPECT_GT(bad.rhat_max, 1.5);
  EXPECT_TRUE(bad.flags & kFlagRhat);
  EXPECT_TRUE(bad.flags & kFlagLowEss);

  // The default sampler on the same cycle converges.
  const LaneCycleEstimate good =
      FitLaneCycle(s.cycle, lane, f, LaneCycleFitOptions{}, 1);
  EXPECT_LT(good.rhat_max, 1.05);
  EXPECT_FALSE(good.flags & kFlagRhat && good.rhat_max > 1.05);
}

TEST(LaneCycleFitTest, SameSeedSameResultOtherSeedOtherDraws) {
  const Lane lane;
  std::mt19937_64 rng(9);
  const GpKernelOptions gp;
  const LaneCycleFitOptions o;
  const SyntheticCycle s = Draw(rng, lane, o.bounds, gp);
  const GpFactor f(s.cycle.t_s, gp);
  const LaneCycleEstimate a = FitLaneCycle(s.cycle, lane, f, o, 5);
  const LaneCycleEstimate b = FitLaneCycle(s.cycle, lane, f, o, 5);
  const LaneCycleEstimate c = FitLaneCycle(s.cycle, lane, f, o, 6);
  EXPECT_EQ(a.v_n.mean, b.v_n.mean);
  EXPECT_EQ(a.delay_draws, b.delay_draws);
  EXPECT_NE(a.v_n.mean, c.v_n.mean);
}

TEST(LaneCycleFitTest, PaperModeMeansTheLastQuarterOfAcceptedSamples) {
  const Lane lane;
  std::mt19937_64 rng(10);
  const GpKernelOptions gp;
  LaneCycleFitOptions o;
  o.sampler.paper = true;
  o.sampler.chains = 1;
  const SyntheticCycle s = Draw(rng, lane, o.bounds, gp);
  const GpFactor f(s.cycle.t_s, gp);
  const ChainOutput chain = RunLaneCycleChain(s.cycle, lane, f, o, 3, 0);
  ASSERT_EQ(chain.draws.size(), 1000u);
  const size_t drop = static_cast<size_t>(chain.accepted_states.size() * 0.75);
  double mean = 0;
  for (size_t i = drop; i < chain.accepted_states.size(); ++i)
    mean += chain.accepted_states[i][0];
  mean /= chain.accepted_states.size() - drop;
  const LaneCycleEstimate e = SummarizeLaneCycle(s.cycle, lane, {chain}, o);
  EXPECT_NEAR(e.v_n.mean, mean, 1e-12);
  EXPECT_EQ(e.draws, static_cast<int>(chain.accepted_states.size() - drop));
}

TEST(LaneCycleFitTest, TooFewSamplesIsReportedNotFitted) {
  const Lane lane;
  LaneCycle c;
  c.red_s = 60;
  c.green_s = 40;
  c.flow_complete = true;
  c.t_s = {2.5, 7.5};
  c.count_veh = {1, 1};
  const GpFactor f(c.t_s, GpKernelOptions{});
  const LaneCycleEstimate e =
      FitLaneCycle(c, lane, f, LaneCycleFitOptions{}, 1);
  EXPECT_EQ(e.status, FitStatus::kTooFewSamples);
}

TEST(LaneCycleFitTest, FlagsOversaturationAndQueueBeyondRange) {
  // A long red with heavy arrivals and little discharge.
  const Lane lane;
  const LaneCycle c = testing::ModelCycle(lane, 110, 30, 15, {0.45, 0.5, 18});
  const GpFactor f(c.t_s, GpKernelOptions{});
  const LaneCycleEstimate e =
      FitLaneCycle(c, lane, f, LaneCycleFitOptions{}, 1);
  ASSERT_EQ(e.status, FitStatus::kOk);
  EXPECT_TRUE(e.flags & kFlagBeyondRange) << FlagNames(e.flags);
  EXPECT_GT(e.max_queue_m.q50, lane.detection_range_m);
  EXPECT_FALSE(e.flags & kFlagAtStorage) << FlagNames(e.flags);
  // The same queue on a link that ends within 20 m of it fills the link.
  Lane short_link = lane;
  short_link.storage_m = e.max_queue_m.q50 + 15.0;
  const LaneCycleEstimate s =
      FitLaneCycle(c, short_link, f, LaneCycleFitOptions{}, 1);
  EXPECT_TRUE(s.flags & kFlagAtStorage) << FlagNames(s.flags);
  EXPECT_NE(FlagNames(s.flags).find("at_storage"), std::string::npos);
  // long_queue marks a median at twice the range or more.
  EXPECT_EQ((e.flags & kFlagLongQueue) != 0,
            e.max_queue_m.q50 >= 2.0 * lane.detection_range_m)
      << FlagNames(e.flags) << " " << e.max_queue_m.q50;
}

// nearly_cleared marks an oversaturated estimate whose median end residual
// is under nearly_cleared_veh, and nothing else. The end residual of a draw
// is its third coordinate, spread evenly over [0, 10): the median is 5.
TEST(LaneCycleFitTest, FlagsANearlyClearedJam) {
  const Lane lane;
  const LaneCycle c = testing::ModelCycle(lane, 60, 40, 10, {0.1, 0.5, 0});
  std::vector<ChainOutput> chains(4);
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 500; ++i)
      chains[k].draws.push_back(
          {0.1, 0.5, 10.0 * ((i * 4 + k) % 2000) / 2000.0});
  auto flags = [&](double threshold, bool oversaturated, bool residual) {
    LaneCycleFitOptions o;
    o.nearly_cleared_veh = threshold;
    return SummarizeChains(
               c, lane, chains, o,
               [&](const Point3& x) {
                 DrawQuantities q;
                 q.end_residual_veh = x[2];
                 q.oversaturated = oversaturated;
                 return q;
               },
               residual)
        .flags;
  };
  EXPECT_TRUE(flags(8.0, true, true) & kFlagOversaturated);
  EXPECT_TRUE(flags(8.0, true, true) & kFlagNearlyCleared);
  EXPECT_TRUE(flags(5.1, true, true) & kFlagNearlyCleared);
  EXPECT_FALSE(flags(4.9, true, true) & kFlagNearlyCleared);
  // Not oversaturated, or a model that carries no residual: never.
  EXPECT_FALSE(flags(1e9, false, true) & kFlagNearlyCleared);
  EXPECT_FALSE(flags(1e9, true, false) & kFlagNearlyCleared);
  EXPECT_NE(FlagNames(flags(8.0, true, true)).find("nearly_cleared"),
            std::string::npos);
}

// A summary that the chains will run on from stops once theta's own
// diagnostics fail, without the queue model; where they pass it is the full
// summary. Either way its R-hat and ESS flags are the full summary's, so
// the decision to run on, and the result, do not change.
TEST(LaneCycleFitTest, AProvisionalSummaryStopsWhereThetaFails) {
  const Lane lane;
  const LaneCycle c = testing::ModelCycle(lane, 60, 40, 10, {0.1, 0.5, 0});
  auto chains_of = [](double shift) {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal;
    std::vector<ChainOutput> chains(4);
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < 1000; ++i)
        chains[k].draws.push_back({0.1 + 0.01 * normal(rng) + (k ? 0 : shift),
                                   0.5 + 0.02 * normal(rng),
                                   2.0 + 0.5 * normal(rng)});
    return chains;
  };
  int model_calls = 0;
  const DrawQuantityBatchFn quantities = [&](const Point3* x, int count,
                                             DrawQuantities* out) {
    ++model_calls;
    for (int i = 0; i < count; ++i) {
      out[i] = DrawQuantities{};
      out[i].delay_veh_s = 100.0 * x[i][0] + x[i][2];
      out[i].max_queue_m = 10.0 * x[i][2];
    }
  };
  const LaneCycleFitOptions o;
  const unsigned diagnosed = kFlagRhat | kFlagLowEss;
  // Chain 0 off by three posterior sds in v_n: R-hat fails.
  const std::vector<ChainOutput> stuck = chains_of(0.03);
  const LaneCycleEstimate full =
      SummarizeChains(c, lane, stuck, o, quantities, true, false);
  EXPECT_EQ(model_calls, 1);
  ASSERT_TRUE(full.flags & kFlagRhat);
  EXPECT_FALSE(full.provisional);
  model_calls = 0;
  const LaneCycleEstimate stop =
      SummarizeChains(c, lane, stuck, o, quantities, true, true);
  EXPECT_EQ(model_calls, 0);
  EXPECT_TRUE(stop.provisional);
  // The flags of the first quantity that fails (r_0 passes, v_n fails):
  // some of the full summary's, and no others.
  EXPECT_NE(stop.flags & diagnosed, 0u);
  EXPECT_EQ(stop.flags & diagnosed & ~full.flags, 0u);
  EXPECT_EQ(stop.xi0.mean, full.xi0.mean);
  EXPECT_EQ(stop.v_n.mean, full.v_n.mean);
  EXPECT_EQ(stop.diagnostics[0].rhat, full.diagnostics[0].rhat);
  // ... and nothing after it: v_s was never summarised.
  EXPECT_NE(stop.v_s.mean, full.v_s.mean);
  // Mixed chains: the provisional summary is the full one.
  const std::vector<ChainOutput> mixed = chains_of(0.0);
  const LaneCycleEstimate a =
      SummarizeChains(c, lane, mixed, o, quantities, true, false);
  const LaneCycleEstimate b =
      SummarizeChains(c, lane, mixed, o, quantities, true, true);
  EXPECT_FALSE(a.flags & diagnosed);
  EXPECT_FALSE(b.provisional);
  EXPECT_EQ(b.flags, a.flags);
  EXPECT_EQ(b.delay_veh_s.mean, a.delay_veh_s.mean);
  EXPECT_EQ(b.max_queue_m.q95, a.max_queue_m.q95);
  EXPECT_EQ(b.diagnostics[3].ess_bulk, a.diagnostics[3].ess_bulk);
}

// The queue-length flags, worked by hand on a lane with a 100-m range and
// 300 m of storage (at_storage from 280 m at the 20-m margin).
TEST(LaneCycleFitTest, QueueFlagsByHand) {
  Lane lane;
  lane.detection_range_m = 100.0;
  lane.storage_m = 300.0;
  const LaneCycleFitOptions o;  // nearly_cleared under 12 veh
  EXPECT_EQ(QueueFlags(lane, o, false, 50.0, NAN), 0u);
  EXPECT_EQ(QueueFlags(lane, o, false, 150.0, NAN), kFlagBeyondRange);
  EXPECT_EQ(QueueFlags(lane, o, false, 200.0, NAN),
            kFlagBeyondRange | kFlagLongQueue);
  EXPECT_EQ(
      QueueFlags(lane, o, true, 285.0, 30.0),
      kFlagOversaturated | kFlagBeyondRange | kFlagLongQueue | kFlagAtStorage);
  EXPECT_EQ(QueueFlags(lane, o, true, 150.0, 5.0),
            kFlagOversaturated | kFlagBeyondRange | kFlagNearlyCleared);
  // Not oversaturated, or no residual known: never nearly_cleared.
  EXPECT_EQ(QueueFlags(lane, o, false, 150.0, 5.0), kFlagBeyondRange);
  EXPECT_EQ(QueueFlags(lane, o, true, 150.0, NAN),
            kFlagOversaturated | kFlagBeyondRange);
  // No storage length: no at_storage, however long.
  lane.storage_m = INFINITY;
  EXPECT_FALSE(QueueFlags(lane, o, true, 5000.0, 30.0) & kFlagAtStorage);
}

// validate reads the flags back from lane_cycles.csv: every mask survives
// the round trip, and a name the reader does not know is left out.
TEST(LaneCycleFitTest, FlagNamesRoundTrip) {
  for (unsigned mask = 0; mask < (1u << 14); ++mask)
    ASSERT_EQ(FlagsFromNames(FlagNames(mask)), mask) << FlagNames(mask);
  EXPECT_EQ(FlagsFromNames("long_queue;no_such_flag;oversaturated"),
            kFlagLongQueue | kFlagOversaturated);
  EXPECT_EQ(FlagsFromNames(""), 0u);
  // A name is matched whole, not as a part of another.
  EXPECT_EQ(FlagsFromNames("oversaturated_x"), 0u);
}

}  // namespace
}  // namespace d2tsc
