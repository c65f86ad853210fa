// CeresFit: the smoothed maximum-likelihood fit of theta (DESIGN.md §8).
// The GP negative log-likelihood is a sum of squares of whitened residuals,
// 0.5 |L^{-1} (x^n - xi(theta))|^2 + const, minimised by Ceres with
// automatic derivatives of the SmoothQueueModel and bounds on theta. The
// constraint v_n < v_s is kept by fitting (v_n, d = v_s - v_n, xi_0) with
// d > 0. A few starts guard against the local minima of the kinked model.
#ifndef D2TSC_ESTIMATION_CERES_FIT_H_
#define D2TSC_ESTIMATION_CERES_FIT_H_

#include <string>

#include "estimation/gp_likelihood.h"
#include "estimation/intersection.h"
#include "estimation/lane_cycle.h"
#include "estimation/lane_cycle_fit.h"
#include "estimation/queue_model.h"

namespace d2tsc {

struct CeresFitOptions {
  // Smoothing width w of every min/max/clamp (veh or s); smaller is closer
  // to the exact model but rougher for the optimiser.
  double smoothing_width = 0.1;
  int max_iterations = 50;  // per start
  int starts = 3;           // starting points, from low to high demand
  void Validate() const;    // throws OptionError naming the field
};

struct CeresFitResult {
  Theta theta;
  double cost = 0.0;        // 0.5 |whitened residual|^2 at the optimum
  bool usable = false;      // Ceres reported a usable solution
  std::string termination;  // Ceres termination type of the best start
  int iterations = 0;       // iterations of the best start
};

CeresFitResult FitLaneCycleCeres(const LaneCycle& cycle, const Lane& lane,
                                 const GpFactor& factor,
                                 const ParameterBounds& bounds,
                                 const CeresFitOptions& options);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_CERES_FIT_H_
