// NewellLanes: the Newell model's curves (model/newell_model.h) for one
// SIMD vector of thetas, one theta per lane: what the batch density and the
// batch quantities share. Included once per Highway target by each of
// those kernels (the toggle below), after <hwy/highway.h>.
#if defined(D2TSC_ESTIMATION_INFERENCE_NEWELL_LANES_INL_H_) == \
    defined(HWY_TARGET_TOGGLE)
#ifdef D2TSC_ESTIMATION_INFERENCE_NEWELL_LANES_INL_H_
#undef D2TSC_ESTIMATION_INFERENCE_NEWELL_LANES_INL_H_
#else
#define D2TSC_ESTIMATION_INFERENCE_NEWELL_LANES_INL_H_
#endif

#include <hwy/highway.h>

#include <algorithm>

#include "estimation/inference/newell_curve_geometry.h"

HWY_BEFORE_NAMESPACE();
namespace d2tsc {
namespace HWY_NAMESPACE {
namespace newell_lanes {
namespace hn = hwy::HWY_NAMESPACE;

using Geometry = NewellCurveGeometry;

template <class D>
struct Curves {
  using Vec = hn::Vec<D>;
  D d;
  Geometry g;
  Vec v, s, r0;
  Vec prev_rate;  // departure rate before t = 0
  Vec cap;        // N_cap

  Curves(const Geometry& geometry, Vec v_n, Vec v_s, Vec r)
      : g(geometry), v(v_n), s(v_s), r0(r), cap(hn::Set(d, g.capacity_veh)) {
    // v_s (at most its mean rate when known) where the previous green left
    // a queue, v_n where not, ramped over the first vehicle.
    Vec saturated = s;
    if (g.prev_known && g.prev_green_s > 0)
      saturated = hn::Min(s, hn::Set(d, g.prev_rate_cap));
    prev_rate =
        hn::MulAdd(hn::Sub(saturated, v), hn::Min(hn::Set(d, 1.0), r0), v);
  }
  // A(t) = r_0 + v_n t.
  HWY_INLINE Vec Arrivals(double t) const {
    return hn::MulAdd(v, hn::Set(d, t), r0);
  }
  // D(t) at a time known for every lane.
  HWY_INLINE Vec Departures(double t) const {
    if (t < 0.0)
      return hn::Mul(prev_rate, hn::Set(d, std::max(t, -g.prev_green_s)));
    return hn::Min(hn::Mul(s, hn::Set(d, std::max(0.0, t - g.red_s))),
                   Arrivals(t));
  }
  // The count's two terms at t: vehicles that entered the range, and the
  // jam cap; xi(t) = max(0, min(entered, jam)).
  HWY_INLINE void Terms(double t, Vec* entered, Vec* jam) const {
    const Vec dep = Departures(t);
    *entered = hn::Sub(Arrivals(t + g.lead_s), dep);
    *jam = hn::Sub(hn::Add(cap, Departures(t - g.starting_wave_s)), dep);
  }
  // The green's discharge: the vertical queue at its start V(T_r), whether
  // the queue clears within the green, and the cycle's departures D(T_c).
  HWY_INLINE void Discharge(Vec* vg, hn::Mask<D>* clears,
                            Vec* departures) const {
    *vg = Arrivals(g.red_s);
    *clears =
        hn::And(hn::Gt(s, v),
                hn::Le(*vg, hn::Mul(hn::Sub(s, v), hn::Set(d, g.green_s))));
    *departures = hn::IfThenElse(*clears, Arrivals(g.red_s + g.green_s),
                                 hn::Mul(s, hn::Set(d, g.green_s)));
  }
  HWY_INLINE Vec Count(double t) const {
    Vec entered, jam;
    Terms(t, &entered, &jam);
    return hn::Max(hn::Zero(d), hn::Min(entered, jam));
  }
};

}  // namespace newell_lanes
}  // namespace HWY_NAMESPACE
}  // namespace d2tsc
HWY_AFTER_NAMESPACE();

#endif  // D2TSC_ESTIMATION_INFERENCE_NEWELL_LANES_INL_H_
