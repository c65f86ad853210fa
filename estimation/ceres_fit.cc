#include "estimation/ceres_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "estimation/input_error.h"
#include "estimation/smooth_queue_model.h"

namespace d2tsc {

void CeresFitOptions::Validate() const {
  if (!(smoothing_width > 0))
    throw OptionError("smoothing_width", "must be positive");
  if (max_iterations < 1)
    throw OptionError("max_iterations", "must be at least 1");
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

}  // namespace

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
