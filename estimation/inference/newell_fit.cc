#include "estimation/inference/newell_fit.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "estimation/inference/copula_sampler.h"
#include "estimation/inference/fit_input_dump.h"
#include "estimation/inference/r0_stretch.h"
#include "estimation/inference/seed_sequence.h"

namespace d2tsc {

LaneCycleEstimate FitNewellLaneCycle(
    const LaneCycle& c, const Lane& lane, const NewellLane& newell_lane,
    const GpFactor* factor, const LaneCycleFitOptions& options,
    const NewellOptions& priors, const NewellFitMethod& method, const Box& box,
    const CarriedState& carried, std::uint64_t run_seed,
    std::vector<ChainOutput>* chains) {
  chains->resize(options.sampler.chains);
  const NewellCycle geometry = ToNewellCycle(c, carried);
  const NewellQuantities realised(
      newell_lane, geometry, priors.correct_to_counts ? &c : nullptr, factor);
  auto quantities = [&](const Point3* x, int count, DrawQuantities* out) {
    realised.Batch(x, count, out);
  };
  if (factor == nullptr)
    return SummarizeChains(c, lane, {}, options, quantities, true);
  const NewellCycleDensity target(c, lane, *factor, priors, box, carried);
  CeresFitResult map;
  if (method.ceres || (method.mh && method.laplace))
    map = FitNewellCeres(c, newell_lane, geometry, *factor, box,
                         target.MapPrior(), method.ceres_options);
  if (!method.mh) {
    LaneCycleEstimate e = CeresPointEstimate(
        c, lane, map, options, [&](const Point3& x) { return realised(x); },
        true);
    if (e.status == FitStatus::kOk) AttachCeresFit(map, &e);
    return e;
  }
  const bool laplace = method.laplace && map.usable && map.has_covariance;
  const bool copula = laplace && options.sampler.copula;
  const LaplaceProposal proposal{
      Point3(map.theta.v_n, map.theta.v_s, map.theta.xi0), map.covariance};
  if (method.dump)
    method.dump->Add(c, lane.id, *factor, newell_lane, geometry, target,
                     realised, box, laplace ? &proposal : nullptr,
                     priors.correct_to_counts);
  std::vector<std::uint64_t> seeds(options.sampler.chains);
  for (int ch = 0; ch < options.sampler.chains; ++ch)
    seeds[ch] = ChainSeed(run_seed, c.lane, c.start_s, ch);
  // The copula chains move in the stretched coordinate of r_0, sheared
  // along the departures where the cycle clears (r0_stretch.h); what they
  // return is mapped back for the summaries.
  double shear = 0.0;
  if (priors.shear_to_departures && copula) {
    const NewellModel at_map(newell_lane, geometry,
                             {map.theta.v_n, map.theta.v_s, map.theta.xi0});
    const NewellMapPrior mp = target.MapPrior();
    if (!at_map.QueueDelay().oversaturated &&
        mp.flow_veh >= priors.shear_min_flow_sds * mp.flow_sd_veh)
      shear = 1.0 / c.cycle_s();
  }
  const R0Stretch stretch(priors.r0_stretch_slope, priors.r0_stretch_knee_veh,
                          shear);
  const StretchedDensity stretched(target, stretch, box.lower[0], box.upper[0]);
  const LogDensity& chain_target =
      stretch.identity() ? static_cast<const LogDensity&>(target) : stretched;
  const Box chain_box = stretch.ToChains(box);
  std::vector<ChainOutput> chain_draws;  // in the chains' coordinate
  // Without a stretch ToTheta is the identity to the bit.
  auto to_theta = [&] { *chains = stretch.ToTheta(chain_draws); };
  // The first attempt's early look: a summary of the draws so far that
  // passes R-hat and ESS is the estimate (provisional: it stops where
  // theta fails, and then the chains go on).
  const int retries = copula ? options.sampler.copula_retries : 0;
  LaneCycleEstimate early_estimate;
  EarlyCheck early;
  early.stop = [&](const std::vector<ChainOutput>& draws) {
    *chains = stretch.ToTheta(draws);
    early_estimate =
        SummarizeChains(c, lane, *chains, options, quantities, true, true);
    return early_estimate.status == FitStatus::kOk &&
           !(early_estimate.flags & (kFlagRhat | kFlagLowEss));
  };
  if (copula) {
    chain_draws = RunCopulaChains(chain_target, chain_box, options.sampler,
                                  stretch.ToChains(proposal), seeds, &early);
    to_theta();
  } else {
    for (int ch = 0; ch < options.sampler.chains; ++ch) {
      const std::uint64_t seed = seeds[ch];
      if (laplace) {
        (*chains)[ch] =
            RunLaplaceChain(target, box, options.sampler, proposal, seed);
        continue;
      }
      if (!map.usable) {
        (*chains)[ch] = RunChain(target, box, options.sampler, seed);
        continue;
      }
      // Near the MAP: a jitter of 5% of the box, from the chain's own stream.
      std::mt19937_64 rng(seed ^ 0x5eedc3e5ULL);
      std::normal_distribution<double> normal;
      const Point3 centre(map.theta.v_n, map.theta.v_s, map.theta.xi0);
      Point3 init;
      for (int d = 0; d < 3; ++d)
        init[d] = std::clamp(
            centre[d] + 0.05 * (box.upper[d] - box.lower[d]) * normal(rng),
            box.lower[d], box.upper[d]);
      (*chains)[ch] = RunChain(target, box, options.sampler, seed, &init);
    }
  }
  // Diagnostics that fail send the chains on, with a proposal fitted to
  // all their draws so far, for copula_retry_factor times as many kept
  // draws; what is kept and diagnosed is the last attempt's alone. An
  // attempt that will be run on from is summarised only as far as its
  // failure shows (provisional).
  LaneCycleEstimate e = early.stopped
                            ? early_estimate
                            : SummarizeChains(c, lane, *chains, options,
                                              quantities, true, retries > 0);
  if (copula) {
    int kept = static_cast<int>((*chains)[0].draws.size());
    for (int attempt = 1;
         attempt <= options.sampler.copula_retries &&
         (e.flags & (kFlagRhat | kFlagLowEss)) && e.status == FitStatus::kOk;
         ++attempt) {
      kept = static_cast<int>(kept * options.sampler.copula_retry_factor);
      std::vector<std::uint64_t> attempt_seeds(seeds.size());
      for (size_t ch = 0; ch < seeds.size(); ++ch)
        attempt_seeds[ch] =
            StreamSeed({seeds[ch], static_cast<std::uint64_t>(attempt)});
      // The same early look, at the first attempt's share of the draws.
      const int first_kept = options.sampler.copula_kept_iterations();
      const int look = static_cast<int>(
          static_cast<long>(options.sampler.copula_early_kept) * kept /
          std::max(1, first_kept));
      early.stopped = false;
      chain_draws =
          ContinueCopulaChains(chain_target, chain_box, options.sampler,
                               chain_draws, attempt_seeds, kept, &early, look);
      to_theta();
      e = early.stopped ? early_estimate
                        : SummarizeChains(c, lane, *chains, options, quantities,
                                          true, attempt < retries);
      e.sampler_attempts = 1 + attempt;
    }
    for (const ChainOutput& ch : *chains)
      if (ch.adaptation_failed) e.flags |= kFlagProposalFallback;
  }
  if (method.ceres && e.status == FitStatus::kOk) AttachCeresFit(map, &e);
  return e;
}

namespace {

// What a fitted lane-cycle passes to the next.
CarriedState CarryForward(const LaneCycle& c, const LaneCycleEstimate& e) {
  CarriedState carried;
  carried.valid = true;
  carried.end_s = c.end_s();
  carried.zero_share = e.cleared_share;
  // Moments of the residual where the queue did not clear, from those of
  // all draws (cleared draws contribute zeros).
  const double left = std::max(1.0 - e.cleared_share, 1e-9);
  const double m1 = e.end_residual_veh.mean;
  const double m2 = e.end_residual_veh.sd * e.end_residual_veh.sd + m1 * m1;
  carried.residual_mean_veh = m1 / left;
  carried.residual_sd_veh = std::sqrt(std::max(
      0.0, m2 / left - carried.residual_mean_veh * carried.residual_mean_veh));
  carried.departures_veh = e.departures_veh.mean;
  return carried;
}

// Whether the counts saw the lane-cycle's residual queue: at the posterior
// means some count is of vehicles that entered the range, not the jam cap
// (the queue's back was in the range), r_0 is pinned (a sd of two vehicles,
// or half the carried prior's), and the queue left at the cycle's end fits
// in the range. (In a jam a short residual with an arrival rate above
// saturation explains the red's counts as well as the long one, and leaves
// a queue longer than the range behind.)
bool ResidualSeen(const LaneCycle& c, const NewellLane& lane,
                  const CarriedState& carried, const LaneCycleEstimate& e,
                  const NewellOptions& o) {
  if (e.status != FitStatus::kOk || c.t_s.empty()) return false;
  const NewellModel m(lane, ToNewellCycle(c, carried),
                      {e.v_n.mean, e.v_s.mean, e.xi0.mean});
  const double prior_sd =
      std::hypot(std::hypot(carried.residual_sd_veh, o.residual_noise_veh),
                 o.residual_noise_share * carried.residual_mean_veh);
  bool free = false;
  for (double t : c.t_s) free = free || m.FreeAt(t);
  // A point estimate (the Ceres MAP) has no spread to check.
  const bool pinned = std::isnan(e.xi0.sd) || e.xi0.sd < 2.0 ||
                      (carried.valid && e.xi0.sd < 0.5 * prior_sd);
  return free && pinned && e.end_residual_veh.mean <= lane.capacity_veh();
}

}  // namespace

std::vector<double> LaneDemand(const std::vector<LaneCycle>& cycles,
                               const std::vector<int>& ids, const Lane& lane,
                               const NewellOptions& o) {
  const int n = static_cast<int>(ids.size());
  std::vector<double> mid(n), rate(n), weight(n, 0.0);
  for (int p = 0; p < n; ++p) {
    const LaneCycle& c = cycles[ids[p]];
    mid[p] = c.start_s + 0.5 * c.cycle_s();
    rate[p] = std::max(0.0, c.cycle_flow_veh) / c.cycle_s();
    const bool cleared =
        !c.count_veh.empty() &&
        c.count_veh.back() < o.demand_saturated_share * lane.capacity_veh();
    if (cleared && c.flow_complete) weight[p] = c.cycle_s();
  }
  std::vector<double> demand(n, NAN);
  const double W = o.demand_window_s;
  for (int p = 0, lo = 0; p < n; ++p) {
    while (mid[lo] < mid[p] - W) ++lo;
    double sum = 0.0, norm = 0.0;
    for (int q = lo; q < n && mid[q] <= mid[p] + W; ++q) {
      const double w = weight[q] * (1.0 - std::abs(mid[q] - mid[p]) / W);
      sum += w * rate[q];
      norm += w;
    }
    if (norm > 0) demand[p] = sum / norm;
  }
  // Across stretches with no cleared cycle in reach: linear in time between
  // the nearest known values (the nearest one at either end).
  int prev = -1;
  for (int p = 0; p <= n; ++p) {
    if (p < n && std::isnan(demand[p])) continue;
    for (int q = prev + 1; q < p; ++q) {
      if (prev < 0 && p == n) {
        demand[q] = rate[q];
      } else if (prev < 0) {
        demand[q] = demand[p];
      } else if (p == n) {
        demand[q] = demand[prev];
      } else {
        const double f = (mid[q] - mid[prev]) / (mid[p] - mid[prev]);
        demand[q] = demand[prev] + f * (demand[p] - demand[prev]);
      }
    }
    prev = p;
  }
  return demand;
}

void NewellLaneResiduals(const std::vector<LaneCycle>& cycles,
                         const std::vector<int>& ids, const Lane& lane,
                         const NewellOptions& options,
                         const std::vector<LaneCycleEstimate>& estimates,
                         std::vector<std::vector<double>>* times,
                         std::vector<std::vector<double>>* residuals) {
  const NewellLane newell_lane = NewellLaneOf(lane, options.halt_time_s);
  for (size_t p = 0; p < ids.size(); ++p) {
    const LaneCycle& c = cycles[ids[p]];
    const LaneCycleEstimate& e = estimates[ids[p]];
    if (e.status != FitStatus::kOk || c.t_s.empty()) continue;
    CarriedState carried;
    if (p > 0) {
      const LaneCycle& prev = cycles[ids[p - 1]];
      const LaneCycleEstimate& pe = estimates[ids[p - 1]];
      if (pe.status == FitStatus::kOk &&
          std::abs(prev.end_s() - c.start_s) < 1e-6) {
        carried.valid = true;
        carried.departures_veh = pe.departures_veh.mean;
      }
    }
    const NewellModel m(newell_lane, ToNewellCycle(c, carried),
                        {e.v_n.mean, e.v_s.mean, e.xi0.mean});
    std::vector<double> r(c.t_s.size());
    for (size_t i = 0; i < r.size(); ++i)
      r[i] = c.count_veh[i] - m.Count(c.t_s[i]);
    times->push_back(c.t_s);
    residuals->push_back(std::move(r));
  }
}

void FitNewellLane(const std::vector<LaneCycle>& cycles,
                   const std::vector<int>& ids, const Lane& lane,
                   const std::vector<const GpFactor*>& factors,
                   const LaneCycleFitOptions& options,
                   const NewellOptions& priors, const NewellFitMethod& method,
                   std::uint64_t run_seed,
                   std::vector<LaneCycleEstimate>* estimates) {
  const Box box = NewellBox(lane, options.bounds, priors);
  const NewellLane newell_lane = NewellLaneOf(lane, priors.halt_time_s);
  std::vector<ChainOutput> chains(options.sampler.chains);
  const int n = static_cast<int>(ids.size());
  // Forward pass; before[p] is what cycle p was given.
  std::vector<CarriedState> before(n);
  std::vector<bool> seen(n, false);
  const std::vector<double> demand = LaneDemand(cycles, ids, lane, priors);
  CarriedState carried;
  for (int p = 0; p < n; ++p) {
    const LaneCycle& c = cycles[ids[p]];
    if (carried.valid && std::abs(carried.end_s - c.start_s) > 1e-6)
      carried = CarriedState{};
    carried.demand_veh_s = demand[p];
    before[p] = carried;
    LaneCycleEstimate& e = (*estimates)[ids[p]];
    e = FitNewellLaneCycle(c, lane, newell_lane, factors[ids[p]], options,
                           priors, method, box, carried, run_seed, &chains);
    seen[p] = ResidualSeen(c, newell_lane, carried, e, priors);
    carried = e.status == FitStatus::kOk ? CarryForward(c, e) : CarriedState{};
  }
  // Backward pass over runs of cycles that started with an unseen residual:
  // anchor a saw its queue, a+1..b-1 did not, b did.
  auto ok = [&](int p) {
    return (*estimates)[ids[p]].status == FitStatus::kOk;
  };
  for (int a = 0; a < n; ++a) {
    if (!ok(a) || !seen[a]) continue;
    int b = a + 1;
    while (b < n && ok(b) && before[b].valid && !seen[b]) ++b;
    if (b >= n || b == a + 1 || !ok(b) || !seen[b] || !before[b].valid) {
      a = b - 1;
      continue;
    }
    // Mismatch between the forward prediction of r_0 at b and what b saw.
    const CarriedState& pred = before[b];
    const double predicted = pred.residual_mean_veh * (1.0 - pred.zero_share);
    const double mismatch = (*estimates)[ids[b]].xi0.mean - predicted;
    // The mismatch is spread over the run's arrivals in proportion to their
    // posterior variance: cycles whose counts saw their arrivals take
    // little of it, jammed ones most (the Kalman smoother's allocation for
    // independent arrival errors).
    std::vector<double> weight(b - a);
    double total = 0.0;
    for (int p = a; p < b; ++p) {
      const LaneCycleEstimate& e = (*estimates)[ids[p]];
      const double tc = cycles[ids[p]].cycle_s();
      const double sd = std::isfinite(e.v_n.sd)
                            ? e.v_n.sd
                            : priors.smoothed_arrival_share * e.v_n.mean;
      weight[p - a] = sd * sd * tc * tc + 1e-6;
      total += weight[p - a];
    }
    double before_share = weight[0] / total;
    for (int p = a + 1; p < b; ++p) {
      const LaneCycleEstimate& e = (*estimates)[ids[p]];
      const double share = weight[p - a] / total;
      CarriedState s = before[p];
      s.smoothed = true;
      s.smoothed_r0_veh = std::max(0.0, e.xi0.mean + before_share * mismatch);
      s.smoothed_r0_sd_veh =
          std::sqrt(before_share * (1.0 - before_share) * total + 1.0);
      s.smoothed_v_n = std::max(
          1e-4, e.v_n.mean + share * mismatch / cycles[ids[p]].cycle_s());
      (*estimates)[ids[p]] = FitNewellLaneCycle(
          cycles[ids[p]], lane, newell_lane, factors[ids[p]], options, priors,
          method, box, s, run_seed, &chains);
      before_share += share;
    }
    a = b - 1;
  }
}

}  // namespace d2tsc
