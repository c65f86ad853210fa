#include "estimation/rewards/reward.h"

#include <algorithm>
#include <bit>
#include <boost/random/normal_distribution.hpp>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <tuple>

#include "estimation/inference/seed_sequence.h"
#include "estimation/io/input_error.h"

namespace d2tsc {

void RewardOptions::Validate() const {
  if (!(jam_lane_correlation >= 0.0 && jam_lane_correlation <= 1.0))
    throw OptionError(
        "jam_lane_correlation",
        "must be in [0, 1], got " + std::to_string(jam_lane_correlation));
}

namespace {

// `count` standard normal scores of the stream of an interval's shared
// scores (lane -1) or of the jam starting at (lane, time).
void NormalScores(std::uint64_t seed, int lane, double time_s, size_t count,
                  std::vector<double>* out) {
  std::mt19937_64 rng(
      StreamSeed({seed, 0x5e3dULL, static_cast<std::uint64_t>(lane + 1),
                  std::bit_cast<std::uint64_t>(time_s)}));
  boost::random::normal_distribution<double> normal;
  out->resize(count);
  for (double& z : *out) z = normal(rng);
}

}  // namespace

std::vector<IntervalReward> ComputeRewards(
    const std::vector<LaneCycle>& cycles,
    const std::vector<LaneCycleEstimate>& estimates,
    const RewardOptions& options) {
  options.Validate();
  const double rho = options.jam_lane_correlation;
  std::vector<double> shared, own, latent;
  std::map<double, std::vector<size_t>> by_interval;
  std::map<double, bool> recorded;
  for (size_t i = 0; i < cycles.size(); ++i) {
    by_interval[cycles[i].interval_start_s].push_back(i);
    recorded[cycles[i].interval_start_s] |= cycles[i].interval_recorded;
  }
  std::vector<IntervalReward> out;
  for (const auto& [start, members] : by_interval) {
    // An interval no lane's flows record lies past the data (the last
    // cycles run over its end): no reward row; its lane-cycles stay in
    // lane_cycles.csv as incomplete_flow.
    if (!recorded[start]) continue;
    IntervalReward r;
    r.interval_start_s = start;
    r.lane_cycles = static_cast<int>(members.size());
    double weighted = 0.0, total = 0.0;
    size_t draws = SIZE_MAX;
    for (size_t i : members) {
      const LaneCycleEstimate& e = estimates[i];
      if (e.status != FitStatus::kOk) continue;
      ++r.fitted;
      r.flagged += e.flags != 0;
      r.any_oversaturated |= (e.flags & kFlagOversaturated) != 0;
      r.flow_veh += cycles[i].cycle_flow_veh;
      total += e.delay_veh_s.mean;
      weighted += e.delay_veh_s.mean * cycles[i].cycle_flow_veh;
      draws = std::min(draws, e.delay_draws.size());
    }
    if (r.fitted == 0 || draws == 0 || draws == SIZE_MAX) {
      r.total_delay_veh_s = r.reward_flow_weighted = r.delay_per_vehicle_s =
          PosteriorSummary{NAN, NAN, NAN, NAN, NAN, NAN, NAN};
      out.push_back(r);
      continue;
    }
    std::vector<double> tot(draws, 0.0), wsum(draws, 0.0);
    // The fitted members lane by lane in time; each one's draws are added
    // in their own order, or by rank onto the jam's first cycle's ranks.
    std::vector<size_t> fitted;
    for (size_t i : members)
      if (estimates[i].status == FitStatus::kOk) fitted.push_back(i);
    std::sort(fitted.begin(), fitted.end(), [&](size_t a, size_t b) {
      return std::tie(cycles[a].lane, cycles[a].start_s) <
             std::tie(cycles[b].lane, cycles[b].start_s);
    });
    std::vector<size_t> lead_rank(draws), rank(draws);
    // order <- indices of the first `draws` of d, by increasing value.
    auto by_value = [](const std::vector<double>& d,
                       std::vector<size_t>* order) {
      std::iota(order->begin(), order->end(), 0);
      std::stable_sort(order->begin(), order->end(),
                       [&](size_t a, size_t b) { return d[a] < d[b]; });
    };
    if (rho > 0.0) NormalScores(options.seed, -1, start, draws, &shared);
    for (size_t k = 0; k < fitted.size(); ++k) {
      const size_t i = fitted[k];
      const std::vector<double>& d = estimates[i].delay_draws;
      const bool continues_jam =
          k > 0 && cycles[fitted[k - 1]].lane == cycles[i].lane &&
          (estimates[fitted[k - 1]].flags & kFlagOversaturated);
      const bool starts_jam =
          !continues_jam && (estimates[i].flags & kFlagOversaturated);
      if (!continues_jam && !(starts_jam && rho > 0.0)) {
        for (size_t j = 0; j < draws; ++j) {
          tot[j] += d[j];
          wsum[j] += d[j] * cycles[i].cycle_flow_veh;
        }
        // A jam may start here: keep the rank order of these draws.
        if (starts_jam) by_value(d, &lead_rank);
        continue;
      }
      if (starts_jam) {
        // The joint draws in the order of the jam's latent scores: the
        // r-th smallest of its draws goes to lead_rank[r].
        NormalScores(options.seed, cycles[i].lane, cycles[i].start_s, draws,
                     &own);
        latent.resize(draws);
        for (size_t j = 0; j < draws; ++j)
          latent[j] =
              std::sqrt(rho) * shared[j] + std::sqrt(1.0 - rho) * own[j];
        by_value(latent, &lead_rank);
      }
      by_value(d, &rank);
      for (size_t r = 0; r < draws; ++r) {
        tot[lead_rank[r]] += d[rank[r]];
        wsum[lead_rank[r]] += d[rank[r]] * cycles[i].cycle_flow_veh;
      }
    }
    const double flow = r.flow_veh;
    std::vector<double> reward(draws), per_vehicle(draws);
    for (size_t j = 0; j < draws; ++j) {
      reward[j] = flow > 0 ? wsum[j] / flow : NAN;
      per_vehicle[j] = flow > 0 ? tot[j] / flow : NAN;
    }
    r.total_delay_veh_s = Summarize(tot);
    // A single draw per lane-cycle (a point estimate, --method ceres) gives
    // no interval.
    const bool spread = draws >= 2;
    r.total_delay_veh_s.mean = total;
    if (!spread) {
      PosteriorSummary& p = r.total_delay_veh_s;
      p.sd = p.q05 = p.q25 = p.q75 = p.q95 = NAN;
    }
    if (flow > 0) {
      r.reward_flow_weighted = Summarize(reward);
      r.reward_flow_weighted.mean = weighted / flow;
      r.delay_per_vehicle_s = Summarize(per_vehicle);
      r.delay_per_vehicle_s.mean = total / flow;
      if (!spread)
        for (PosteriorSummary* p :
             {&r.reward_flow_weighted, &r.delay_per_vehicle_s})
          p->sd = p->q05 = p->q25 = p->q75 = p->q95 = NAN;
    } else {
      r.reward_flow_weighted = r.delay_per_vehicle_s =
          PosteriorSummary{NAN, NAN, NAN, NAN, NAN, NAN, NAN};
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace d2tsc
