// NewellModel: the toolkit's default queuing model of one lane-cycle
// (DESIGN.md §15), built like the paper's from cumulative curves but with
// Newell's simplified kinematic wave model at both ends of the camera range,
// so that moving vehicles and residual queues are part of the model.
//
// Time t runs from the start of the lane's red. theta = (v_n, v_s, r_0):
//   A(t) = r_0 + v_n t        virtual arrivals at the stop line (vehicles
//                             that would have crossed by t in free flow);
//                             r_0 is the residual queue carried from the
//                             previous cycle, in vehicles (A(0) - D(0)).
//   D(t) = min(v_s (t - T_r)^+, A(t))   departures, t >= 0: none in the red,
//                             saturation flow while a queue is left.
//   D(t) = r_p max(t, -T_gp)  t < 0, the end of the previous green (length
//                             T_gp), discharging at r_p = v_s when a queue
//                             was left over (r_0 > 0) and at v_n when not.
// The count in the range [0, L] (vehicles whose front is within L of the
// stop line) is Newell's
//   xi(t) = max(0, min(A(t + L/u) - D(t), N_cap + D(t - t^S) - D(t))):
// the first term is every vehicle that has entered the range (queued, and
// moving towards the queue at the free speed u: about v_n L/u of them),
// the second the jam cap, which frees space only as the starting wave
// (speed w = L/t^S) crosses the range.
//
// Queue and delay follow from the same curves. A vehicle joins the standing
// queue of a red whose green starts at b if it arrives at its jam position x
// before the starting wave does (b + x/w); it stands at x = n/k_j, n the
// vehicles ahead of it. The farthest one solves V(b) + v_n x (1/u + 1/w) =
// k_j x, V(b) = A(b) - D(b) the vertical queue at the green's start. The
// queue is of halted vehicles, and one needs a halt time h to halt, so the
// last to halt arrives h before the wave:
//   x* = (V(b) - v_n h) / (k_j - v_n (1/u + 1/w)),   at t* = b + x*/w.
// If the waves do not meet in the cycle, the back at the cycle's end bounds
// it: x(T_c) = (V(b) + v_n (T_c - h - b)) / (k_j - v_n/u). The
// queue of the previous red (green start -T_gp, vertical queue then r_0 +
// the previous green's departures - v_n T_gp) still stands at the start of
// this cycle when r_0 > 0; its back counts when its starting wave reaches it
// after t = 0. The queue is capped at the lane's storage length.
// Delay is the area between the curves in the cycle, int_0^T_c (A - D) dt,
// which is the time lost by every vehicle on the lane when u is each
// vehicle's own free speed.
#ifndef D2TSC_ESTIMATION_MODEL_NEWELL_MODEL_H_
#define D2TSC_ESTIMATION_MODEL_NEWELL_MODEL_H_

#include <algorithm>
#include <cmath>

#include "estimation/io/intersection.h"

namespace d2tsc {

// What the model needs of the lane: geometry and fundamental diagram.
struct NewellLane {
  double range_m = 150.0;                // L: the camera's detection range
  double jam_density_veh_m = 1.0 / 7.5;  // k_j
  double free_speed_m_s = 13.9;          // u: speed of arriving vehicles
  double starting_wave_s = 25.0;         // t^S = L / w
  double storage_m = INFINITY;           // the longest queue the lane holds
  // A vehicle reaching the queue's back halts (the queue counts halted
  // vehicles, below 5.4 km/h) only if the starting wave arrives at least
  // this long after it: it needs the time to brake from u (13.9 m/s at
  // SUMO's default 4.5 m/s^2: 3.1 s).
  double halt_time_s = 3.0;

  double capacity_veh() const { return range_m * jam_density_veh_m; }
  double wave_speed_m_s() const { return range_m / starting_wave_s; }
};

// The Newell model's view of an intersection.json lane.
inline NewellLane NewellLaneOf(const Lane& lane, double halt_time_s) {
  NewellLane n;
  n.range_m = lane.detection_range_m;
  n.jam_density_veh_m = lane.fd.jam_density_veh_m();
  n.free_speed_m_s = lane.fd.free_speed_m_s;
  n.starting_wave_s = lane.fd.starting_wave_time_s;
  n.storage_m = lane.storage_m;
  n.halt_time_s = halt_time_s;
  return n;
}

struct NewellCycle {
  double red_s = 0.0;         // T_r
  double green_s = 0.0;       // T_g
  double prev_green_s = 0.0;  // T_gp: green of the lane's previous cycle
  // Vehicles the previous green discharged, when known (NaN if not).
  double prev_departures_veh = NAN;
  double cycle_s() const { return red_s + green_s; }
};

// theta of the Newell model.
struct NewellTheta {
  double v_n = 0.0;  // arrival rate, veh/s
  double v_s = 0.0;  // saturation flow, veh/s
  double r0 = 0.0;   // residual (vertical) queue at the red's start, veh
};

struct NewellQueueDelay {
  double max_queue_m = 0.0;       // farthest standing vehicle in the cycle
  double delay_veh_s = 0.0;       // int_0^T_c (A - D) dt
  double departures_veh = 0.0;    // D(T_c)
  double end_residual_veh = 0.0;  // A(T_c) - D(T_c): next cycle's r_0
  bool oversaturated = false;     // the queue outlasts the green
  double clear_s = 0.0;  // when the vertical queue empties (T_c if not)
};

class NewellModel {
 public:
  NewellModel(const NewellLane& lane, const NewellCycle& cycle,
              const NewellTheta& theta)
      : lane_(lane), cycle_(cycle), theta_(theta) {
    lead_s_ = lane.range_m / lane.free_speed_m_s;
    cap_ = lane.capacity_veh();
    // The previous green's end discharged at v_s if it left a queue (at no
    // more than its mean rate, when its departures are known); the ramp over
    // the first vehicle keeps the likelihood continuous in r_0.
    double saturated = theta.v_s;
    if (std::isfinite(cycle.prev_departures_veh) && cycle.prev_green_s > 0)
      saturated =
          std::min(saturated, cycle.prev_departures_veh / cycle.prev_green_s);
    prev_rate_ = theta.v_n + (saturated - theta.v_n) * std::min(1.0, theta.r0);
    prev_departures_ = std::isfinite(cycle.prev_departures_veh)
                           ? cycle.prev_departures_veh
                           : prev_rate_ * cycle.prev_green_s;
  }

  double Arrivals(double t) const { return theta_.r0 + theta_.v_n * t; }
  double lead_s() const { return lead_s_; }
  // Both sides computed and one selected, without a branch: the count
  // loops over the samples then vectorise.
  double Departures(double t) const {
    const double before = prev_rate_ * std::max(t, -cycle_.prev_green_s);
    const double after =
        std::min(theta_.v_s * std::max(0.0, t - cycle_.red_s), Arrivals(t));
    return t < 0.0 ? before : after;
  }
  // Whether the count at t is the vehicles that entered the range rather
  // than the jam cap (the range is not jammed).
  bool FreeAt(double t) const {
    const double d = Departures(t);
    return Arrivals(t + lead_s_) - d <=
           cap_ + Departures(t - lane_.starting_wave_s) - d;
  }
  // xi(t): expected count in the detection range.
  double Count(double t) const {
    const double d = Departures(t);
    const double entered = Arrivals(t + lead_s_) - d;
    const double jam = cap_ + Departures(t - lane_.starting_wave_s) - d;
    return std::max(0.0, std::min(entered, jam));
  }
  void Evaluate(const double* t, int n, double* out) const {
    for (int i = 0; i < n; ++i) out[i] = Count(t[i]);
  }

  // D(T_c) alone, as QueueDelay().departures_veh has it (the likelihood's
  // flow term needs only this).
  double CycleDepartures() const {
    const double v = theta_.v_n, s = theta_.v_s;
    const double vg = theta_.r0 + v * cycle_.red_s;
    const bool clears = s > v && vg <= (s - v) * cycle_.green_s;
    return clears ? Arrivals(cycle_.cycle_s()) : s * cycle_.green_s;
  }

  NewellQueueDelay QueueDelay() const {
    const double v = theta_.v_n, s = theta_.v_s, r0 = theta_.r0;
    const double Tr = cycle_.red_s, Tg = cycle_.green_s, Tc = cycle_.cycle_s();
    NewellQueueDelay out;
    // Vertical queue at the green's start, then the discharge.
    const double vg = r0 + v * Tr;
    const bool clears = s > v && vg <= (s - v) * Tg;
    const double busy = clears ? vg / (s - v) : Tg;  // saturated green time
    out.delay_veh_s =
        r0 * Tr + 0.5 * v * Tr * Tr + vg * busy + 0.5 * (v - s) * busy * busy;
    out.departures_veh = CycleDepartures();
    out.end_residual_veh = clears ? 0.0 : vg + (v - s) * Tg;
    out.oversaturated = !clears;
    out.clear_s = Tr + busy;
    const double kj = lane_.jam_density_veh_m, w = lane_.wave_speed_m_s();
    const double per_m = 1.0 / lane_.free_speed_m_s + 1.0 / w;
    // Back of the standing queue of the red whose green starts at b, with
    // vertical queue vb then; 0 if its starting wave met it before t = 0.
    const double halt = lane_.halt_time_s;
    auto back = [&](double b, double vb) {
      if (vb - v * halt <= 0.0) return 0.0;
      const double k_meet = kj - v * per_m;
      if (k_meet > 0.0) {
        const double x = (vb - v * halt) / k_meet;
        const double t = b + x / w;
        if (t <= 0.0) return 0.0;
        if (t <= Tc) return x;
      }
      return std::max(0.0, vb + v * (Tc - halt - b)) /
             std::max(kj - v / lane_.free_speed_m_s, 1e-9);
    };
    double q = back(Tr, vg);
    if (r0 > 0.0 && cycle_.prev_green_s > 0.0)
      q = std::max(q, back(-cycle_.prev_green_s,
                           r0 + prev_departures_ - v * cycle_.prev_green_s));
    out.max_queue_m = std::min(q, lane_.storage_m);
    return out;
  }

 private:
  NewellLane lane_;
  NewellCycle cycle_;
  NewellTheta theta_;
  double lead_s_ = 0.0;           // L / u
  double cap_ = 0.0;              // N_cap
  double prev_rate_ = 0.0;        // departure rate before t = 0
  double prev_departures_ = 0.0;  // of the previous green
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_MODEL_NEWELL_MODEL_H_
