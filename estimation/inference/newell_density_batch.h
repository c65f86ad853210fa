// NewellDensityBatch: the Newell lane-cycle log posterior
// (NewellCycleDensity) of many theta at once, one theta per SIMD lane, for
// the sampler's proposals that do not depend on the chain's state (the
// copula's independence draws and the uniform ones, drawn a block ahead).
//
// Lanes across thetas rather than across samples: the model's count, the
// GP quadratic form (L^{-1} r for a whole vector of residuals per row of
// L^{-1}, every lane summing in the same order), the departures' term and
// the priors' mixtures (Highway's vector log, exp and log1p in place of
// libm's scalar calls, which were a fifth of a lane-cycle's fit) run with
// no branch and no horizontal sum. Compiled for every Highway target and
// dispatched at run time like gp_kernels.h; AVX2 and AVX-512 give the same
// bits, lane by lane. It computes in single precision, twice the lanes of
// double: against the scalar NewellCycleDensity (double) the values agree
// to about 1e-6 of their scale (newell_density_batch_test.cc states the
// tolerance), far below what moves an acceptance.
#ifndef D2TSC_ESTIMATION_INFERENCE_NEWELL_DENSITY_BATCH_H_
#define D2TSC_ESTIMATION_INFERENCE_NEWELL_DENSITY_BATCH_H_

#include "estimation/inference/newell_curve_geometry.h"

namespace d2tsc {

// Everything the density needs of one lane-cycle, fixed per lane-cycle:
// the model's geometry (model/newell_model.h), the counts, the GP factor and
// the priors' precomputed terms (each Gauss term is log_c - (x - mean)^2
// inv_2var; an absent one has log_c = -infinity).
struct NewellDensityConstants {
  NewellCurveGeometry curves;
  // The counts: n samples at times t, counts y; the lower-triangular
  // L^{-1} column-major with leading dimension n.
  // The batch computes in single precision (twice the lanes): its copies
  // of the sample times, the counts and L^{-1}.
  int n = 0;
  const float* t = nullptr;
  const float* y = nullptr;
  const float* whiten = nullptr;
  double log_normaliser = 0;
  // The departures' Gaussian around the split cycle flow.
  double flow_veh = 0, flow_sd_veh = 1, flow_log_sd = 0;
  // Priors: v_n (log-normal and uniform), v_s (normal), r_0 (spike,
  // carried residual, uniform).
  double arrival_log_c = 0, arrival_mean = 0, arrival_inv_2var = 0;
  double arrival_uniform = 0;
  double saturation_log_c = 0, saturation_mean = 0, saturation_inv_2var = 0;
  double spike_log_c = 0, spike_mean = 0, spike_inv_2var = 0;
  double residual_log_c = 0, residual_mean = 0, residual_inv_2var = 0;
  double residual_uniform = 0;
};

// The most samples a lane-cycle may have for NewellLogDensityBatch.
constexpr int kNewellBatchMaxSamples = 256;

// out[i] = log p(v_n[i], v_s[i], r0[i]) for i < count (NaN where the
// arithmetic failed: the caller counts those).
void NewellLogDensityBatch(const NewellDensityConstants& k, const double* v_n,
                           const double* v_s, const double* r0, int count,
                           double* out);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_NEWELL_DENSITY_BATCH_H_
