// NewellCycleDensity: the posterior of one lane-cycle's theta = (v_n, v_s,
// r_0) under the Newell model (model/newell_model.h): the GP likelihood of
// its 5-s counts (DESIGN.md §6), a Gaussian likelihood of its departures
// around the split cycle flow, and the priors NewellOptions describes,
// given what the previous cycle carries (CarriedState).
#ifndef D2TSC_ESTIMATION_INFERENCE_NEWELL_CYCLE_DENSITY_H_
#define D2TSC_ESTIMATION_INFERENCE_NEWELL_CYCLE_DENSITY_H_

#include <cmath>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/inference/newell_ceres_fit.h"
#include "estimation/inference/newell_density_batch.h"
#include "estimation/inference/newell_options.h"
#include "estimation/io/intersection.h"
#include "estimation/model/gp_likelihood.h"
#include "estimation/model/newell_model.h"

namespace d2tsc {

// Box of theta for the Newell model on this lane.
Box NewellBox(const Lane& lane, const ParameterBounds& bounds,
              const NewellOptions& priors);

// The unnormalised log posterior of one lane-cycle. Holds scratch space: one
// instance per thread.
class NewellCycleDensity : public LogDensity {
 public:
  NewellCycleDensity(const LaneCycle& cycle, const Lane& lane,
                     const GpFactor& factor, const NewellOptions& priors,
                     const Box& box, const CarriedState& carried);
  double operator()(const Point3& x) const override;
  // The same density in SIMD lanes (newell_density_batch.h), to rounding.
  void EvaluateBatch(const double* x0, const double* x1, const double* x2,
                     int count, double* out) const override;
  // The priors: the forward ones, or around the smoothed values where the
  // carried state is smoothed.
  double LogPrior(const Point3& x) const;
  // Gaussian stand-ins of the priors (and the departures' target), for the
  // Ceres MAP.
  NewellMapPrior MapPrior() const;

  // A weighted normal density's log, constants folded in.
  struct Gauss {
    double log_c = -INFINITY, mean = 0.0, inv_2var = 0.0;
    static Gauss Of(double log_weight, double mean, double sd);
    double operator()(double x) const {
      return log_c - (x - mean) * (x - mean) * inv_2var;
    }
  };
  // The prior's mixture components (an absent one has log_c -infinity).
  struct PriorTerms {
    Gauss log_arrival;  // of log v_n
    double arrival_uniform = -INFINITY;
    Gauss saturation;
    Gauss spike, residual;  // r_0: cleared, carried
    double residual_uniform = -INFINITY;
  };
  // What the density is made of, for FitInputDump.
  const PriorTerms& prior_terms() const { return prior_; }
  double flow_veh() const { return flow_veh_; }
  double flow_sd_veh() const { return flow_sd_veh_; }

 private:
  const GpFactor& factor_;
  NewellLane lane_;
  NewellCycle cycle_;
  NewellOptions priors_;
  Box box_;
  CarriedState carried_;
  double flow_veh_ = 0.0, flow_sd_veh_ = 1.0, flow_log_sd_ = 0.0;
  double demand_veh_s_ = 0.0, demand_log_sd_ = 1.0;
  double residual_sd_ = 1.0;
  void PreparePrior();
  void PrepareBatch();
  PriorTerms prior_;
  PaddedSamples samples_;
  std::vector<float> t_f32_, y_f32_;  // the batch's copies of the samples
  NewellDensityConstants batch_;
};

// The model's cycle geometry: the lane-cycle's timing and what the previous
// cycle's posterior says it discharged.
NewellCycle ToNewellCycle(const LaneCycle& cycle, const CarriedState& carried);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_NEWELL_CYCLE_DENSITY_H_
