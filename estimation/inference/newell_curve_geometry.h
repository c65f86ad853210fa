// NewellCurveGeometry: what the Newell model's cumulative curves
// (model/newell_model.h) need of a lane-cycle, flat, for the SIMD kernels
// that evaluate them for many thetas at once (newell_density_batch.h,
// newell_quantities_batch.h).
#ifndef D2TSC_ESTIMATION_INFERENCE_NEWELL_CURVE_GEOMETRY_H_
#define D2TSC_ESTIMATION_INFERENCE_NEWELL_CURVE_GEOMETRY_H_

#include <cmath>

#include "estimation/model/newell_model.h"

namespace d2tsc {

struct NewellCurveGeometry {
  double red_s = 0, green_s = 0, prev_green_s = 0;  // T_r, T_g, T_gp
  // Departures of the previous green when known, and their mean rate (the
  // cap of the saturated rate before t = 0).
  bool prev_known = false;
  double prev_departures_veh = 0, prev_rate_cap = 0;
  double lead_s = 0;           // L / u
  double capacity_veh = 0;     // N_cap
  double starting_wave_s = 0;  // t^S
};

inline NewellCurveGeometry CurveGeometryOf(const NewellLane& lane,
                                           const NewellCycle& cycle) {
  NewellCurveGeometry g;
  g.red_s = cycle.red_s;
  g.green_s = cycle.green_s;
  g.prev_green_s = cycle.prev_green_s;
  g.prev_known = std::isfinite(cycle.prev_departures_veh);
  g.prev_departures_veh = cycle.prev_departures_veh;
  g.prev_rate_cap = g.prev_known && cycle.prev_green_s > 0
                        ? cycle.prev_departures_veh / cycle.prev_green_s
                        : 0.0;
  g.lead_s = lane.range_m / lane.free_speed_m_s;
  g.capacity_veh = lane.capacity_veh();
  g.starting_wave_s = lane.starting_wave_s;
  return g;
}

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_NEWELL_CURVE_GEOMETRY_H_
