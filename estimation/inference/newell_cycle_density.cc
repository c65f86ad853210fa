#include "estimation/inference/newell_cycle_density.h"

#include <algorithm>
#include <cmath>
#include <numbers>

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
  t_f32_.assign(samples_.t.begin(), samples_.t.begin() + k.n);
  y_f32_.assign(samples_.y.begin(), samples_.y.begin() + k.n);
  k.t = t_f32_.data();
  k.y = y_f32_.data();
  k.whiten = factor_.whitening_f32().data();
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

}  // namespace d2tsc
