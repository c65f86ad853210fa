// Test and benchmark helper: a lane-cycle's 5-s counts sampled from the
// exact queuing model at a known theta.
#ifndef D2TSC_ESTIMATION_MODEL_TEST_CYCLES_H_
#define D2TSC_ESTIMATION_MODEL_TEST_CYCLES_H_

#include "estimation/cycles/lane_cycle.h"
#include "estimation/io/intersection.h"
#include "estimation/model/queue_model.h"

namespace d2tsc::testing {

// Appends samples at 2.5 s, 7.5 s, ... before the cycle's end, with the
// noise-free counts xi_t(theta) of the cycle's red, green and flow.
inline void SampleModelCounts(const Lane& lane, const Theta& theta,
                              LaneCycle* c) {
  const QueueModel m({c->red_s, c->green_s, c->cycle_flow_veh,
                      lane.capacity_veh(), lane.fd.starting_wave_time_s},
                     theta);
  for (double t = 2.5; t < c->cycle_s(); t += 5) {
    c->t_s.push_back(t);
    c->count_veh.push_back(m.Count(t));
  }
}

// A complete lane-cycle of the given red, green and cycle flow, its counts
// sampled as above.
inline LaneCycle ModelCycle(const Lane& lane, double red_s, double green_s,
                            double cycle_flow_veh, const Theta& theta) {
  LaneCycle c;
  c.red_s = red_s;
  c.green_s = green_s;
  c.flow_complete = true;
  c.cycle_flow_veh = cycle_flow_veh;
  SampleModelCounts(lane, theta, &c);
  return c;
}

}  // namespace d2tsc::testing

#endif  // D2TSC_ESTIMATION_MODEL_TEST_CYCLES_H_
