// NewellQuantitiesBatch: NewellQuantities (queue, delay with the
// realised-arrival correction, residual, departures) of many draws at once,
// one draw per SIMD lane: what the summaries compute for every distinct
// draw of a lane-cycle's chains. The model's branches (does the queue
// clear, do the waves meet in the cycle) become selects, and the smoother's
// rows S r run for a whole vector of residuals per row, as far as the
// latest-clearing lane needs. Dispatched at run time like gp_kernels.h;
// AVX2 and AVX-512 give the same bits, lane by lane. It computes in single
// precision (twice the lanes of double): against the scalar
// NewellQuantities the values agree to about 1e-6 of their scale
// (newell_quantities_batch_test.cc states the tolerance).
#ifndef D2TSC_ESTIMATION_INFERENCE_NEWELL_QUANTITIES_BATCH_H_
#define D2TSC_ESTIMATION_INFERENCE_NEWELL_QUANTITIES_BATCH_H_

#include "estimation/inference/newell_curve_geometry.h"

namespace d2tsc {

// The lane-cycle's constants (model/newell_model.h's geometry and lane).
struct NewellQuantityConstants {
  NewellCurveGeometry curves;
  double jam_density_veh_m = 0, free_speed_m_s = 1, wave_speed_m_s = 1;
  double halt_time_s = 0, storage_m = 0;
  // The counts, for the realised-arrival correction (n = 0: none): sample
  // times, counts, the stretch each stands for, and the column-major
  // smoother S with `stride` rows.
  // In single precision, as the batch computes.
  int n = 0;
  const float* t = nullptr;
  const float* y = nullptr;
  const float* dt = nullptr;
  const float* smoother = nullptr;
  int stride = 0;
};

// The most samples a lane-cycle may have for NewellQuantitiesBatch.
constexpr int kNewellQuantitiesMaxSamples = 256;

// For i < count: the quantities of theta (v_n[i], v_s[i], r0[i]).
// `oversaturated` gets 1 or 0.
void NewellQuantitiesBatch(const NewellQuantityConstants& k, const double* v_n,
                           const double* v_s, const double* r0, int count,
                           double* max_queue_m, double* delay_veh_s,
                           double* end_residual_veh, double* departures_veh,
                           double* oversaturated);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_NEWELL_QUANTITIES_BATCH_H_
