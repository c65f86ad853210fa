#include "estimation/inference/ceres_fit.h"

#include <ceres/ceres.h>
#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "estimation/inference/sin_box_transform.h"
#include "estimation/io/input_error.h"
#include "estimation/model/smooth_queue_model.h"

namespace d2tsc {

const char* CeresSolverName(CeresSolver solver) {
  return solver == CeresSolver::kTiny ? "tiny" : "full";
}

CeresSolver ParseCeresSolver(const std::string& name) {
  if (name == "tiny") return CeresSolver::kTiny;
  if (name == "full") return CeresSolver::kFull;
  throw OptionError("ceres_solver", "must be tiny or full, not '" + name + "'");
}

void CeresFitOptions::Validate() const {
  if (!(smoothing_width > 0))
    throw OptionError("smoothing_width", "must be positive");
  if (max_iterations < 1)
    throw OptionError("max_iterations", "must be at least 1");
  if (!(function_tolerance > 0))
    throw OptionError("function_tolerance", "must be positive");
  if (starts < 1 || starts > 3)
    throw OptionError("starts", "must be 1, 2 or 3");
}

namespace {

struct WhitenedResidual {
  const LaneCycle* cycle;
  const Eigen::MatrixXd* whiten;  // L^{-1}
  CycleGeometry geometry;
  double width;

  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    const SmoothQueueModel<T> m(geometry, p[0], p[0] + p[1], p[2], width);
    const int n = static_cast<int>(cycle->t_s.size());
    std::vector<T> r(n);
    for (int i = 0; i < n; ++i)
      r[i] = T(cycle->count_veh[i]) - m.Count(cycle->t_s[i]);
    for (int i = 0; i < n; ++i) {
      T s(0.0);
      for (int j = 0; j <= i; ++j) s += (*whiten)(i, j) * r[j];
      residual[i] = s;
    }
    return true;
  }
};

// The tiny solver's residual of the transformed parameters u (see
// sin_box_transform.h), whitened in place.
struct TransformedResidual {
  const LaneCycle* cycle;
  const Eigen::MatrixXd* whiten;  // L^{-1}
  CycleGeometry geometry;
  double width;
  SinBoxTransform box;

  int NumResiduals() const { return static_cast<int>(cycle->t_s.size()); }
  template <typename T>
  bool operator()(const T* u, T* residual) const {
    T p[3];
    box.ToBox(u, p);
    const SmoothQueueModel<T> m(geometry, p[0], p[0] + p[1], p[2], width);
    const int n = NumResiduals();
    for (int i = 0; i < n; ++i)
      residual[i] = T(cycle->count_veh[i]) - m.Count(cycle->t_s[i]);
    WhitenInPlace(*whiten, n, residual);
    return true;
  }
};

using TinyAutoDiff =
    ceres::TinySolverAutoDiffFunction<TransformedResidual, Eigen::Dynamic, 3>;
using TinySolver = ceres::TinySolver<TinyAutoDiff>;

}  // namespace

const char* TinySolverStatusName(int status) {
  switch (status) {
    case ceres::TinySolver<TinyAutoDiff>::GRADIENT_TOO_SMALL:
      return "GRADIENT_TOO_SMALL";
    case ceres::TinySolver<TinyAutoDiff>::RELATIVE_STEP_SIZE_TOO_SMALL:
      return "RELATIVE_STEP_SIZE_TOO_SMALL";
    case ceres::TinySolver<TinyAutoDiff>::COST_TOO_SMALL:
      return "COST_TOO_SMALL";
    case ceres::TinySolver<TinyAutoDiff>::HIT_MAX_ITERATIONS:
      return "HIT_MAX_ITERATIONS";
    case ceres::TinySolver<TinyAutoDiff>::COST_CHANGE_TOO_SMALL:
      return "COST_CHANGE_TOO_SMALL";
  }
  return "UNKNOWN";
}

LaneCycleEstimate CeresPointEstimate(const LaneCycle& cycle, const Lane& lane,
                                     const CeresFitResult& fit,
                                     const LaneCycleFitOptions& o,
                                     const DrawQuantityFn& quantities,
                                     bool carries_residual) {
  LaneCycleEstimate e;
  e.status = PrecheckLaneCycle(cycle, o);
  if (e.status != FitStatus::kOk) return e;
  const double nan = NAN;
  auto point = [&](double v) {
    return PosteriorSummary{v, nan, nan, nan, v, nan, nan};
  };
  for (ConvergenceDiagnostics& d : e.diagnostics) d = {nan, nan, nan};
  e.rhat_max = e.ess_min = e.acceptance = nan;
  if (!fit.usable) {
    e.flags |= kFlagCeresFailed;
    e.v_n = e.v_s = e.xi0 = e.max_queue_m = e.delay_veh_s = point(nan);
    return e;
  }
  const DrawQuantities qd =
      quantities(Point3(fit.theta.v_n, fit.theta.v_s, fit.theta.xi0));
  e.v_n = point(fit.theta.v_n);
  e.v_s = point(fit.theta.v_s);
  e.xi0 = point(fit.theta.xi0);
  e.max_queue_m = point(qd.max_queue_m);
  e.delay_veh_s = point(qd.delay_veh_s);
  e.end_residual_veh = point(qd.end_residual_veh);
  e.departures_veh = point(qd.departures_veh);
  e.cleared_share = qd.oversaturated ? 0.0 : 1.0;
  e.delay_draws = {qd.delay_veh_s};
  e.draws = 1;
  e.oversaturated_share = qd.oversaturated;
  e.beyond_range_share = qd.max_queue_m > lane.detection_range_m;
  e.flags |= QueueFlags(lane, o, qd.oversaturated, qd.max_queue_m,
                        carries_residual ? qd.end_residual_veh : NAN);
  if (cycle.count_gap) e.flags |= kFlagCountGap;
  if (cycle.flow_split_fallback) e.flags |= kFlagFlowFallback;
  return e;
}

void AttachCeresFit(const CeresFitResult& fit, LaneCycleEstimate* e) {
  e->has_ceres = true;
  e->ceres_theta = fit.theta;
  e->ceres_cost = fit.cost;
  e->ceres_termination = fit.termination;
  e->ceres_iterations = fit.iterations;
  if (!fit.usable) {
    e->flags |= kFlagCeresFailed;
    return;
  }
  const PosteriorSummary* s[3] = {&e->v_n, &e->v_s, &e->xi0};
  const double c[3] = {fit.theta.v_n, fit.theta.v_s, fit.theta.xi0};
  for (int k = 0; k < 3; ++k)
    if (std::isfinite(s[k]->sd) && std::abs(s[k]->mean - c[k]) > s[k]->sd)
      e->flags |= kFlagMethodsDisagree;
}

CeresFitResult FitLaneCycleCeres(const LaneCycle& cycle, const Lane& lane,
                                 const GpFactor& factor,
                                 const ParameterBounds& b,
                                 const CeresFitOptions& o) {
  o.Validate();
  CycleGeometry g;
  g.red_s = cycle.red_s;
  g.green_s = cycle.green_s;
  g.flow_veh = std::max(0.0, cycle.cycle_flow_veh);
  g.capacity_veh = lane.capacity_veh();
  g.starting_wave_s = lane.fd.starting_wave_time_s;
  const double cap = lane.capacity_veh();
  const double d_min = 1e-3, d_max = b.v_s_max_veh_s;
  // Starts: light, medium and heavy demand.
  const double starts[3][3] = {
      {0.05, 0.45, 0.1 * cap}, {0.2, 0.3, 0.4 * cap}, {0.4, 0.15, 0.8 * cap}};
  CeresFitResult best;
  best.cost = INFINITY;
  if (o.solver == CeresSolver::kTiny) {
    const TransformedResidual residual{
        &cycle,
        &factor.whitening(),
        g,
        o.smoothing_width,
        {{0.0, d_min, 0.0}, {b.v_n_max_veh_s, d_max, cap}}};
    const TinyAutoDiff function(residual);
    TinySolver solver;
    solver.options.max_num_iterations = o.max_iterations;
    solver.options.function_tolerance = o.function_tolerance;
    for (int k = 0; k < o.starts; ++k) {
      Eigen::Vector3d u;
      const double start[3] = {std::min(starts[k][0], b.v_n_max_veh_s),
                               starts[k][1], starts[k][2]};
      for (int d = 0; d < 3; ++d)
        u[d] = residual.box.Unconstrained(d, start[d]);
      const TinySolver::Summary& summary = solver.Solve(function, &u);
      if (std::isfinite(summary.final_cost) && summary.final_cost < best.cost) {
        const Point3 p = residual.box.Parameters(u.data());
        best.cost = summary.final_cost;
        best.theta = {p[0], p[0] + p[1], p[2]};
        best.usable = true;
        best.termination = TinySolverStatusName(summary.status);
        best.iterations = summary.iterations;
      }
    }
    if (!best.usable) best.termination = "FAILURE";
    return best;
  }
  for (int k = 0; k < o.starts; ++k) {
    double p[3] = {std::min(starts[k][0], b.v_n_max_veh_s), starts[k][1],
                   starts[k][2]};
    ceres::Problem::Options po;
    ceres::Problem problem(po);
    auto* cost =
        new ceres::AutoDiffCostFunction<WhitenedResidual, ceres::DYNAMIC, 3>(
            new WhitenedResidual{&cycle, &factor.whitening(), g,
                                 o.smoothing_width},
            static_cast<int>(cycle.t_s.size()));
    problem.AddResidualBlock(cost, nullptr, p);
    problem.SetParameterLowerBound(p, 0, 0.0);
    problem.SetParameterUpperBound(p, 0, b.v_n_max_veh_s);
    problem.SetParameterLowerBound(p, 1, d_min);
    problem.SetParameterUpperBound(p, 1, d_max);
    problem.SetParameterLowerBound(p, 2, 0.0);
    problem.SetParameterUpperBound(p, 2, cap);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = o.max_iterations;
    so.logging_type = ceres::SILENT;
    so.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (summary.IsSolutionUsable() && summary.final_cost < best.cost) {
      best.cost = summary.final_cost;
      best.theta = {p[0], p[0] + p[1], p[2]};
      best.usable = true;
      best.termination =
          ceres::TerminationTypeToString(summary.termination_type);
      best.iterations = static_cast<int>(summary.iterations.size());
    }
  }
  if (!best.usable) best.termination = "FAILURE";
  return best;
}

}  // namespace d2tsc
