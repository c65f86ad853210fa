#include "estimation/inference/newell_fit.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "estimation/inference/copula_sampler.h"
#include "estimation/inference/fit_input_dump.h"
#include "estimation/inference/r0_stretch.h"
#include "estimation/inference/seed_sequence.h"
#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

constexpr double kLogSqrt2Pi = 0.91893853320467274178;  // log sqrt(2 pi)

// With log(sd) given: the departures' term takes it once per lane-cycle.
double LogNormalPdf(double x, double mean, double sd, double log_sd) {
  const double z = (x - mean) / sd;
  return -0.5 * z * z - log_sd - kLogSqrt2Pi;
}

// log(sum exp(a_i)) of a few terms, -inf terms allowed. The largest term's
// exp is 1, and a term 40 below it adds less than 1e-17 to the sum: neither
// costs an exp (this runs at every step of every chain).
template <size_t N>
inline double LogSumExp(const double (&terms)[N]) {
  double top = -INFINITY;
  for (double a : terms) top = std::max(top, a);
  if (!std::isfinite(top)) return top;
  double rest = 0.0;
  bool skipped_top = false;
  for (double a : terms) {
    if (a == top && !skipped_top) {
      skipped_top = true;
    } else if (a - top > -40.0) {
      rest += std::exp(a - top);
    }
  }
  return rest > 0.0 ? top + std::log1p(rest) : top;
}

}  // namespace

void NewellOptions::Validate() const {
  if (!(flow_sd_veh > 0)) throw OptionError("flow_sd_veh", "must be positive");
  if (!(flow_sd_share >= 0))
    throw OptionError("flow_sd_share", "must be non-negative");
  if (!(demand_log_sd > 0))
    throw OptionError("demand_log_sd", "must be positive");
  if (!(demand_window_s > 0))
    throw OptionError("demand_window_s", "must be positive");
  if (!(demand_saturated_share > 0 && demand_saturated_share <= 1))
    throw OptionError("demand_saturated_share", "must be in (0, 1]");
  if (!(arrival_uniform_weight > 0 && arrival_uniform_weight < 1))
    throw OptionError("arrival_uniform_weight", "must be in (0, 1)");
  if (!(saturation_sd_veh_s > 0))
    throw OptionError("saturation_sd_veh_s", "must be positive");
  if (!(saturation_mean_veh_s > 0))
    throw OptionError("saturation_mean_veh_s", "must be positive");
  if (!(residual_noise_veh > 0))
    throw OptionError("residual_noise_veh", "must be positive");
  if (!(residual_noise_share >= 0))
    throw OptionError("residual_noise_share", "must be non-negative");
  if (!(residual_zero_scale_veh > 0))
    throw OptionError("residual_zero_scale_veh", "must be positive");
  R0Stretch(r0_stretch_slope, r0_stretch_knee_veh);  // throws naming them
  if (!(shear_min_flow_sds >= 0))
    throw OptionError("shear_min_flow_sds", "must be non-negative");
  if (!(halt_time_s >= 0))
    throw OptionError("halt_time_s", "must be non-negative");
  if (!(default_storage_m > 0))
    throw OptionError("default_storage_m", "must be positive");
}

Box NewellBox(const Lane& lane, const ParameterBounds& b,
              const NewellOptions& p) {
  const double storage =
      std::isfinite(lane.storage_m) ? lane.storage_m : p.default_storage_m;
  Box box;
  box.lower = Point3(0.0, b.v_s_min_veh_s, 0.0);
  box.upper = Point3(b.v_n_max_veh_s, b.v_s_max_veh_s,
                     storage * lane.fd.jam_density_veh_m());
  return box;
}

NewellCycleDensity::NewellCycleDensity(const LaneCycle& cycle, const Lane& lane,
                                       const GpFactor& factor,
                                       const NewellOptions& priors,
                                       const Box& box,
                                       const CarriedState& carried)
    : factor_(factor),
      lane_(NewellLaneOf(lane, priors.halt_time_s)),
      cycle_(ToNewellCycle(cycle, carried)),
      priors_(priors),
      box_(box),
      carried_(carried),
      samples_(cycle, factor) {
  flow_veh_ = std::max(0.0, cycle.cycle_flow_veh);
  flow_sd_veh_ =
      std::hypot(priors.flow_sd_veh, priors.flow_sd_share * flow_veh_);
  flow_log_sd_ = std::log(flow_sd_veh_);
  demand_log_sd_ = std::sqrt(
      priors.demand_log_sd * priors.demand_log_sd +
      1.0 / std::max(std::max(carried.demand_veh_s, 1e-4) * cycle.cycle_s(),
                     0.5));
  // The log-normal's mean, not its median, is the demand: a jam's arrivals
  // are not seen, and a biased mean would drift its residual queue.
  demand_veh_s_ = std::max(carried.demand_veh_s, 1e-4) *
                  std::exp(-0.5 * demand_log_sd_ * demand_log_sd_);
  if (carried_.valid)
    residual_sd_ = std::sqrt(
        carried_.residual_sd_veh * carried_.residual_sd_veh +
        priors.residual_noise_veh * priors.residual_noise_veh +
        std::pow(priors.residual_noise_share * carried_.residual_mean_veh, 2));
  PreparePrior();
  PrepareBatch();
}

void NewellCycleDensity::PrepareBatch() {
  NewellDensityConstants& k = batch_;
  k.curves = CurveGeometryOf(lane_, cycle_);
  k.n = factor_.size();
  k.t = samples_.t.data();
  k.y = samples_.y.data();
  k.whiten = factor_.whitening().data();
  k.log_normaliser = factor_.log_normaliser();
  k.flow_veh = flow_veh_;
  k.flow_sd_veh = flow_sd_veh_;
  k.flow_log_sd = flow_log_sd_;
  const PriorTerms& p = prior_;
  k.arrival_log_c = p.log_arrival.log_c;
  k.arrival_mean = p.log_arrival.mean;
  k.arrival_inv_2var = p.log_arrival.inv_2var;
  k.arrival_uniform = p.arrival_uniform;
  k.saturation_log_c = p.saturation.log_c;
  k.saturation_mean = p.saturation.mean;
  k.saturation_inv_2var = p.saturation.inv_2var;
  k.spike_log_c = p.spike.log_c;
  k.spike_mean = p.spike.mean;
  k.spike_inv_2var = p.spike.inv_2var;
  k.residual_log_c = p.residual.log_c;
  k.residual_mean = p.residual.mean;
  k.residual_inv_2var = p.residual.inv_2var;
  k.residual_uniform = p.residual_uniform;
}

void NewellCycleDensity::EvaluateBatch(const double* x0, const double* x1,
                                       const double* x2, int count,
                                       double* out) const {
  if (batch_.n > kNewellBatchMaxSamples) {
    LogDensity::EvaluateBatch(x0, x1, x2, count, out);
    return;
  }
  NewellLogDensityBatch(batch_, x0, x1, x2, count, out);
}

NewellCycleDensity::Gauss NewellCycleDensity::Gauss::Of(double log_weight,
                                                        double mean,
                                                        double sd) {
  return {log_weight - std::log(sd) - kLogSqrt2Pi, mean, 0.5 / (sd * sd)};
}

void NewellCycleDensity::PreparePrior() {
  const NewellOptions& p = priors_;
  const double u = p.arrival_uniform_weight;
  const double r_max = box_.upper[2];
  prior_.arrival_uniform = std::log(u / (box_.upper[0] - box_.lower[0]));
  prior_.saturation =
      Gauss::Of(0.0, p.saturation_mean_veh_s, p.saturation_sd_veh_s);
  if (carried_.smoothed) {
    prior_.log_arrival = Gauss::Of(
        std::log(1.0 - u), std::log(std::max(carried_.smoothed_v_n, 1e-4)),
        p.smoothed_arrival_log_sd);
    prior_.residual = Gauss::Of(std::log(0.98), carried_.smoothed_r0_veh,
                                carried_.smoothed_r0_sd_veh);
    prior_.residual_uniform = std::log(0.02 / r_max);
    return;
  }
  // Arrival rate: around the lane's demand, and a uniform floor.
  prior_.log_arrival =
      Gauss::Of(std::log(1.0 - u), std::log(demand_veh_s_), demand_log_sd_);
  // Residual queue: a half-normal spike at zero (the last queue cleared),
  // the carried residual, and a uniform floor.
  const double spike_scale = p.residual_zero_scale_veh;
  if (carried_.valid) {
    const double p0 = std::clamp(carried_.zero_share, 0.02, 0.98);
    const double mu = carried_.residual_mean_veh, sd = residual_sd_;
    // Normal truncated at zero: renormalise by P(N(mu, sd) > 0).
    const double above = 0.5 * std::erfc(-mu / (sd * std::numbers::sqrt2));
    prior_.spike = Gauss::Of(std::log(2.0 * 0.98 * p0), 0.0, spike_scale);
    prior_.residual = Gauss::Of(
        std::log(0.98 * (1.0 - p0)) - std::log(std::max(above, 1e-300)), mu,
        sd);
    prior_.residual_uniform = std::log(0.02 / r_max);
  } else {
    prior_.spike = Gauss::Of(std::log(2.0 * 0.5), 0.0, spike_scale);
    prior_.residual_uniform = std::log(0.5 / r_max);
  }
}

// The prior's constants are computed once per lane-cycle (PreparePrior):
// per evaluation it costs a log and the mixtures' exps.
double NewellCycleDensity::LogPrior(const Point3& x) const {
  // At v_n = 0 only the uniform floor is left.
  double lv = prior_.arrival_uniform;
  if (x[0] > 0.0) {
    const double lx = std::log(x[0]);
    lv = LogSumExp({prior_.log_arrival(lx) - lx, prior_.arrival_uniform});
  }
  const double ls = prior_.saturation(x[1]);
  const double lr = LogSumExp(
      {prior_.spike(x[2]), prior_.residual(x[2]), prior_.residual_uniform});
  return lv + ls + lr;
}

NewellMapPrior NewellCycleDensity::MapPrior() const {
  NewellMapPrior m;
  m.flow_veh = flow_veh_;
  m.flow_sd_veh = flow_sd_veh_;
  m.v_s_mean = priors_.saturation_mean_veh_s;
  m.v_s_sd = priors_.saturation_sd_veh_s;
  if (carried_.smoothed) {
    m.v_n_median = carried_.smoothed_v_n;
    m.v_n_log_sd = priors_.smoothed_arrival_log_sd;
    m.r0_mean_veh = carried_.smoothed_r0_veh;
    m.r0_sd_veh = carried_.smoothed_r0_sd_veh;
    return m;
  }
  m.v_n_median = demand_veh_s_;
  m.v_n_log_sd = demand_log_sd_;
  // The prior's dominant part: the cleared spike, the carried residual, or,
  // with nothing carried, a wide one the counts decide.
  if (!carried_.valid) {
    m.r0_mean_veh = 0.0;
    m.r0_sd_veh = 0.25 * box_.upper[2];
  } else if (carried_.zero_share >= 0.5) {
    m.r0_mean_veh = 0.0;
    m.r0_sd_veh = priors_.residual_zero_scale_veh;
  } else {
    m.r0_mean_veh = carried_.residual_mean_veh;
    m.r0_sd_veh = residual_sd_;
  }
  return m;
}

double NewellCycleDensity::operator()(const Point3& x) const {
  const NewellModel model(lane_, cycle_, {x[0], x[1], x[2]});
  double* r = samples_.residual.data();
  model.Evaluate(samples_.t.data(), static_cast<int>(samples_.t.size()), r);
  samples_.Residual(r);
  const double departures = model.CycleDepartures();
  return factor_.LogDensity(r) +
         LogNormalPdf(departures, flow_veh_, flow_sd_veh_, flow_log_sd_) +
         LogPrior(x);
}

NewellCycle ToNewellCycle(const LaneCycle& cycle, const CarriedState& carried) {
  return {cycle.red_s, cycle.green_s, cycle.prev_green_s,
          carried.valid ? carried.departures_veh : NAN};
}

NewellQuantities::NewellQuantities(const NewellLane& lane,
                                   const NewellCycle& cycle,
                                   const LaneCycle* counts,
                                   const GpFactor* factor)
    : lane_(lane), cycle_(cycle), factor_(counts ? factor : nullptr) {
  NewellQuantityConstants& k = batch_;
  k.curves = CurveGeometryOf(lane, cycle);
  k.jam_density_veh_m = lane.jam_density_veh_m;
  k.free_speed_m_s = lane.free_speed_m_s;
  k.wave_speed_m_s = lane.wave_speed_m_s();
  k.halt_time_s = lane.halt_time_s;
  k.storage_m = lane.storage_m;
  if (factor_ == nullptr) return;
  const int n = static_cast<int>(counts->t_s.size());
  t_ = Eigen::Map<const Eigen::VectorXd>(counts->t_s.data(), n);
  y_ = Eigen::Map<const Eigen::VectorXd>(counts->count_veh.data(), n);
  r_.resize(n);
  g_.resize(factor_->padded_size());
  term_.resize(n);
  dt_.resize(n);
  for (int i = 0; i < n; ++i)
    dt_[i] = (i + 1 < n ? t_[i + 1] : cycle_.cycle_s()) - t_[i];
  k.n = n;
  k.t = t_.data();
  k.y = y_.data();
  k.dt = dt_.data();
  k.smoother = factor_->smoother().data();
  k.stride = factor_->padded_size();
}

void NewellQuantities::Batch(const Point3* x, int count,
                             DrawQuantities* out) const {
  if (batch_.n > kNewellQuantitiesMaxSamples) {
    for (int i = 0; i < count; ++i) out[i] = (*this)(x[i]);
    return;
  }
  // Scratch per thread, grown to the largest batch: no allocation per call.
  thread_local std::vector<double> scratch;
  scratch.resize(8 * static_cast<size_t>(count));
  double* in[3] = {scratch.data(), scratch.data() + count,
                   scratch.data() + 2 * count};
  double* q[5];
  for (int j = 0; j < 5; ++j) q[j] = scratch.data() + (3 + j) * count;
  for (int i = 0; i < count; ++i)
    for (int d = 0; d < 3; ++d) in[d][i] = x[i][d];
  NewellQuantitiesBatch(batch_, in[0], in[1], in[2], count, q[0], q[1], q[2],
                        q[3], q[4]);
  for (int i = 0; i < count; ++i)
    out[i] = {q[0][i], q[1][i], q[2][i], q[3][i], q[4][i] != 0.0};
}

DrawQuantities NewellQuantities::operator()(const Point3& x) const {
  const NewellModel m(lane_, cycle_, {x[0], x[1], x[2]});
  const NewellQueueDelay qd = m.QueueDelay();
  DrawQuantities out{qd.max_queue_m, qd.delay_veh_s, qd.end_residual_veh,
                     qd.departures_veh, qd.oversaturated};
  if (factor_ == nullptr) return out;
  const int n = static_cast<int>(t_.size());
  const double* t = t_.data();
  double* r = r_.data();
  for (int i = 0; i < n; ++i) r[i] = y_[i] - m.Count(t[i]);
  // The samples are in time order: those before the queue clears are a
  // prefix, and their smooth residuals S r one product with the smoother's
  // top rows.
  const double lead = m.lead_s();
  int k = 0;
  while (k < n && t[k] + lead < qd.clear_s) ++k;
  factor_->SmoothPrefix(r, k, g_.data());
  // Delay: each sample stands for the stretch dt up to the next one. The
  // terms are branch-free (so the loop vectorises) and summed in order.
  const double* g = g_.data();
  double* term = term_.data();
  for (int i = 0; i < k; ++i) {
    const double s = t[i] + lead;
    const double v = m.Arrivals(s) - m.Departures(s);
    const double e = dt_[i] * (std::max(0.0, v + g[i]) - v);
    term[i] = m.FreeAt(t[i]) ? e : 0.0;
  }
  double extra = 0.0;
  for (int i = 0; i < k; ++i) extra += term[i];
  out.delay_veh_s = std::max(0.0, qd.delay_veh_s + extra);
  return out;
}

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
  if (copula) {
    chain_draws = RunCopulaChains(chain_target, chain_box, options.sampler,
                                  stretch.ToChains(proposal), seeds);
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
  LaneCycleEstimate e =
      SummarizeChains(c, lane, *chains, options, quantities, true);
  // Diagnostics that fail send the chains on, with a proposal fitted to
  // all their draws so far, for copula_retry_factor times as many kept
  // draws; what is kept and diagnosed is the last attempt's alone.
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
      chain_draws =
          ContinueCopulaChains(chain_target, chain_box, options.sampler,
                               chain_draws, attempt_seeds, kept);
      to_theta();
      e = SummarizeChains(c, lane, *chains, options, quantities, true);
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
