// Test and benchmark helper: one lane's run of cycles drawn from the
// Newell model, with the jams that make a lane-cycle's posterior hard.
#ifndef D2TSC_ESTIMATION_INFERENCE_TEST_NEWELL_LANE_H_
#define D2TSC_ESTIMATION_INFERENCE_TEST_NEWELL_LANE_H_

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/io/intersection.h"
#include "estimation/model/gp_likelihood.h"
#include "estimation/model/newell_model.h"

namespace d2tsc::testing {

// A lane's run of cycles drawn from the Newell model: 40 cycles of 120 s
// whose demand rises past capacity and falls again, so that some carry a
// residual queue past the range (the backward pass runs), with the
// exponential GP noise the default kernel learns on SUMO days.
struct NewellLaneDay {
  Lane lane;
  std::vector<LaneCycle> cycles;
  std::vector<int> ids;
  GpKernelOptions gp;
  std::unique_ptr<GpFactor> factor;
  NewellLaneDay() {
    lane.storage_m = 480.0;
    gp.shape = GpKernelShape::kExponential;
    gp.h0 = 0.4;
    gp.length_scale_s = 12.0;
    gp.eta = 0.15;
    const NewellLane nl = NewellLaneOf(lane, 3.0);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> normal;
    double r0 = 0.0, prev = NAN;
    std::vector<double> t;
    for (double x = 2.5; x < 120.0; x += 5.0) t.push_back(x);
    factor = std::make_unique<GpFactor>(t, gp);
    for (int k = 0; k < 40; ++k) {
      LaneCycle c;
      c.start_s = 120.0 * k;
      c.red_s = 80.0;
      c.green_s = 40.0;
      c.prev_green_s = 40.0;
      c.flow_complete = true;
      const double v = 0.08 + 0.1 * std::exp(-std::pow((k - 20) / 8.0, 2));
      const NewellModel m(nl, {80.0, 40.0, 40.0, prev}, {v, 0.45, r0});
      const NewellQueueDelay qd = m.QueueDelay();
      const Eigen::VectorXd z = Eigen::VectorXd::NullaryExpr(
          static_cast<int>(t.size()), [&] { return normal(rng); });
      const Eigen::VectorXd e = factor->cholesky() * z;
      for (size_t i = 0; i < t.size(); ++i) {
        c.t_s.push_back(t[i]);
        c.count_veh.push_back(std::max(0.0, std::round(m.Count(t[i]) + e[i])));
      }
      c.cycle_flow_veh = qd.departures_veh;
      prev = qd.departures_veh;
      r0 = qd.end_residual_veh;
      ids.push_back(k);
      cycles.push_back(std::move(c));
    }
  }
};

}  // namespace d2tsc::testing

#endif  // D2TSC_ESTIMATION_INFERENCE_TEST_NEWELL_LANE_H_
