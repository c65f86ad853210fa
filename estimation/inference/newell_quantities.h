// NewellQuantities: the max queue, delay, residual and departures of draws
// of theta for one lane-cycle under the Newell model, corrected to the
// realised arrivals where the counts see them.
#ifndef D2TSC_ESTIMATION_INFERENCE_NEWELL_QUANTITIES_H_
#define D2TSC_ESTIMATION_INFERENCE_NEWELL_QUANTITIES_H_

#include <Eigen/Core>
#include <vector>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/inference/newell_quantities_batch.h"
#include "estimation/model/gp_likelihood.h"
#include "estimation/model/newell_model.h"

namespace d2tsc {

// Queue and delay of one draw of theta. With counts (a GP factor), the
// delay is that of the realised arrivals: where the model's count is of
// vehicles that entered the range (not the jam cap), the smooth part of the
// residual g = S (x^n - xi) at sample time t is a surplus or deficit of
// vehicles that reach the stop line at t + L/u, so the vertical queue
// there is max(0, V(t + L/u) + g(t)) until the queue clears. (The same
// correction of the max queue, by g(T_r - L/u) vehicles at the green's
// start, measured worse on the training days: 16.9% against 15.1% MAPE.)
// Holds scratch space: one instance per thread.
class NewellQuantities {
 public:
  NewellQuantities(const NewellLane& lane, const NewellCycle& cycle,
                   const LaneCycle* counts, const GpFactor* factor);
  DrawQuantities operator()(const Point3& x) const;
  // The same for x[0..count), in SIMD lanes (newell_quantities_batch.h),
  // to rounding.
  void Batch(const Point3* x, int count, DrawQuantities* out) const;

 private:
  NewellLane lane_;
  NewellCycle cycle_;
  const GpFactor* factor_;
  NewellQuantityConstants batch_;
  Eigen::VectorXd t_, y_, dt_;
  std::vector<float> t_f32_, y_f32_, dt_f32_;  // the batch's copies
  mutable Eigen::VectorXd r_, g_, term_;  // g_: padded to the factor's blocks
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_NEWELL_QUANTITIES_H_
