// CeresFit: the smoothed maximum-likelihood fit of theta (DESIGN.md §8).
// The GP negative log-likelihood is a sum of squares of whitened residuals,
// 0.5 |L^{-1} (x^n - xi(theta))|^2 + const, minimised by Ceres with
// automatic derivatives of the SmoothQueueModel and bounds on theta. The
// constraint v_n < v_s is kept by fitting (v_n, d = v_s - v_n, xi_0) with
// d > 0. The kinked model has local minima; more starts find lower costs,
// which on the measured days are worse estimates (the heavy-demand start
// explains the counts with a long queue the data do not show).
// Two Ceres solvers:
//  - tiny (default): ceres::TinySolver, Ceres' Levenberg-Marquardt for
//    small dense problems, with no per-iteration allocation or problem
//    set-up. It has no bounds, so each parameter is fitted through Minuit's
//    transform p = lo + (hi - lo) (sin u + 1) / 2, which keeps it in
//    [lo, hi] and is smooth, with no scale to tune.
//  - full: ceres::Solve with box bounds on the parameters (DENSE_QR), whose
//    set-up costs more than the whole tiny fit.
#ifndef D2TSC_ESTIMATION_INFERENCE_CERES_FIT_H_
#define D2TSC_ESTIMATION_INFERENCE_CERES_FIT_H_

#include <string>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/io/intersection.h"
#include "estimation/model/gp_likelihood.h"
#include "estimation/model/queue_model.h"

namespace d2tsc {

enum class CeresSolver { kTiny, kFull };
// "tiny" / "full"; ParseCeresSolver throws OptionError("ceres_solver") on
// anything else.
const char* CeresSolverName(CeresSolver solver);
CeresSolver ParseCeresSolver(const std::string& name);

struct CeresFitOptions {
  // Smoothing width w of every min/max/clamp (veh or s); smaller is closer
  // to the exact model but rougher for the optimiser.
  double smoothing_width = 0.1;
  // Which Ceres solver minimises the cost (see above).
  CeresSolver solver = CeresSolver::kTiny;
  int max_iterations = 50;  // per start
  // Tiny solver: stop when a step changes the negative log-likelihood by
  // less than half this (TinySolver's absolute function tolerance). Near
  // the smoothed kinks its steps shrink to gains of 1e-4 per iteration,
  // far below what the data can tell apart: 1e-3 stops there (30 samples:
  // 15 iterations instead of 47, 0.08 above the optimum) with the same
  // accuracy on the measured days (ACCURACY.md).
  double function_tolerance = 1e-3;
  // Starting points, from light to heavy demand. One is the default: the
  // lowest cost of three starts is a worse estimate on model-generated and
  // SUMO days alike (ACCURACY.md), and one start is 3x faster.
  int starts = 1;
  void Validate() const;  // throws OptionError naming the field
};

struct CeresFitResult {
  Theta theta;
  double cost = 0.0;    // 0.5 |whitened residual|^2 at the optimum
  bool usable = false;  // Ceres reported a usable solution
  // Termination of the best start: ceres::Solve's termination type, or
  // TinySolver's status.
  std::string termination;
  int iterations = 0;  // iterations of the best start
  // The Newell MAP: the Gauss-Newton inverse Hessian of the cost at the
  // optimum, (J'J)^{-1} in theta, when J'J is positive definite (the
  // Laplace approximation the MH chains propose from).
  bool has_covariance = false;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

// The name of a ceres::TinySolver status (the same for every instance).
const char* TinySolverStatusName(int status);

// The estimate of `--method ceres`: the optimum as a point (no posterior
// spread: sd and quantiles are NaN, one delay "draw" for the rewards), with
// queue and delay from `quantities` at the optimum; `carries_residual`:
// the model's quantities include the queue left at the cycle's end.
LaneCycleEstimate CeresPointEstimate(const LaneCycle& cycle, const Lane& lane,
                                     const CeresFitResult& fit,
                                     const LaneCycleFitOptions& options,
                                     const DrawQuantityFn& quantities,
                                     bool carries_residual);

// Records the Ceres fit on an estimate; with MH draws, flags a disagreement
// of more than one posterior sd in any component of theta.
void AttachCeresFit(const CeresFitResult& fit, LaneCycleEstimate* e);

CeresFitResult FitLaneCycleCeres(const LaneCycle& cycle, const Lane& lane,
                                 const GpFactor& factor,
                                 const ParameterBounds& bounds,
                                 const CeresFitOptions& options);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_CERES_FIT_H_
