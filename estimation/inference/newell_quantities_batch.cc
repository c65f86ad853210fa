// Compiled once per Highway target: foreach_target.h includes this file
// again for each, and the HWY_ONCE part at the end dispatches.
#include "estimation/inference/newell_quantities_batch.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#ifndef HWY_COMPILE_ALL_ATTAINABLE
#define HWY_COMPILE_ALL_ATTAINABLE
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "estimation/inference/newell_quantities_batch.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
// After highway.h: it is compiled once per target too.
#include "estimation/inference/lane_batches-inl.h"
#include "estimation/inference/newell_lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace d2tsc {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Single precision, as the batch density (newell_density_batch.cc): twice
// the lanes. The quantities come out within about 1e-6 of their scale.
using D = hn::ScalableTag<float>;
using Vec = hn::Vec<D>;
using Mask = hn::Mask<D>;
constexpr int kMaxLanes = HWY_MAX_BYTES / sizeof(float);

HWY_INLINE Vec Set(D d, double x) { return hn::Set(d, static_cast<float>(x)); }

struct Out {
  Vec queue, delay, residual, departures, over;
};

// One vector of draws (NewellModel::QueueDelay and NewellQuantities).
HWY_INLINE Out Chunk(const NewellQuantityConstants& k, Vec v, Vec s, Vec r0,
                     float* HWY_RESTRICT res) {
  const D d;
  const size_t lanes = hn::Lanes(d);
  const Vec zero = hn::Zero(d), one = Set(d, 1.0f);
  const double Tr = k.curves.red_s, Tg = k.curves.green_s,
               Tc = k.curves.red_s + k.curves.green_s;
  Out o;
  const newell_lanes::Curves<D> model(k.curves, v, s, r0);
  // Vertical queue at the green's start, then the discharge.
  Vec vg;
  Mask clears;
  model.Discharge(&vg, &clears, &o.departures);
  const Vec s_v = hn::Sub(s, v);
  const Vec busy = hn::IfThenElse(clears, hn::Div(vg, s_v), Set(d, Tg));
  // r_0 T_r + v T_r^2 / 2 + V(T_r) busy + (v - s) busy^2 / 2.
  const Vec half = Set(d, 0.5);
  Vec delay =
      hn::Add(hn::Mul(r0, Set(d, Tr)),
              hn::Mul(hn::Mul(hn::Mul(half, v), Set(d, Tr)), Set(d, Tr)));
  delay = hn::Add(delay, hn::Mul(vg, busy));
  delay =
      hn::Add(delay, hn::Mul(hn::Mul(hn::Mul(half, hn::Neg(s_v)), busy), busy));
  o.residual =
      hn::IfThenElseZero(hn::Not(clears), hn::NegMulAdd(s_v, Set(d, Tg), vg));
  o.over = hn::IfThenZeroElse(clears, one);
  const Vec clear_s = hn::Add(Set(d, Tr), busy);
  // Back of the standing queue of the red whose green starts at b, with
  // vertical queue vb then.
  const double kj = k.jam_density_veh_m, w = k.wave_speed_m_s;
  const double per_m = 1.0 / k.free_speed_m_s + 1.0 / w;
  const double halt = k.halt_time_s;
  const Vec k_meet = hn::NegMulAdd(v, Set(d, per_m), Set(d, kj));
  const Mask meet = hn::Gt(k_meet, zero);
  const Vec k_end = hn::Max(
      hn::Sub(Set(d, kj), hn::Div(v, Set(d, k.free_speed_m_s))), Set(d, 1e-9));
  auto back = [&](double b, Vec vb) {
    const Vec num = hn::NegMulAdd(v, Set(d, halt), vb);
    const Vec x = hn::Div(num, k_meet);
    const Vec t = hn::Add(Set(d, b), hn::Div(x, Set(d, w)));
    const Vec to_end =
        hn::Div(hn::Max(zero, hn::MulAdd(v, Set(d, Tc - halt - b), vb)), k_end);
    Vec q = hn::IfThenElse(hn::And(meet, hn::Le(t, Set(d, Tc))), x, to_end);
    q = hn::IfThenZeroElse(hn::And(meet, hn::Le(t, zero)), q);
    return hn::IfThenZeroElse(hn::Le(num, zero), q);
  };
  Vec q = back(Tr, vg);
  if (k.curves.prev_green_s > 0.0) {
    const Vec prev_departures =
        k.curves.prev_known
            ? Set(d, k.curves.prev_departures_veh)
            : hn::Mul(model.prev_rate, Set(d, k.curves.prev_green_s));
    const Vec vb = hn::NegMulAdd(v, Set(d, k.curves.prev_green_s),
                                 hn::Add(r0, prev_departures));
    q = hn::IfThenElse(hn::Gt(r0, zero),
                       hn::Max(q, back(-k.curves.prev_green_s, vb)), q);
  }
  o.queue = hn::Min(q, Set(d, k.storage_m));
  if (k.n == 0) {
    o.delay = delay;
    return o;
  }
  // The realised-arrival correction: the count residuals, their smooth
  // part S r as far as the latest-clearing lane needs, and each sample's
  // surplus where the range was not jammed and the queue had not cleared.
  const int n = k.n;
  for (int i = 0; i < n; ++i)
    hn::Store(hn::Sub(Set(d, k.y[i]), model.Count(k.t[i])), d, res + i * lanes);
  const double latest = hn::GetLane(hn::MaxOfLanes(d, clear_s));
  int rows = 0;
  while (rows < n && k.t[rows] + k.curves.lead_s < latest) ++rows;
  Vec extra = zero;
  for (int row = 0; row < rows; row += 4) {
    Vec g[4] = {zero, zero, zero, zero};
    for (int j = 0; j < n; ++j) {
      const Vec r = hn::Load(d, res + j * lanes);
      const float* col = k.smoother + static_cast<size_t>(j) * k.stride + row;
      for (int p = 0; p < 4; ++p) g[p] = hn::MulAdd(Set(d, col[p]), r, g[p]);
    }
    for (int p = 0; p < 4 && row + p < rows; ++p) {
      const double t = k.t[row + p];
      const double at = t + k.curves.lead_s;
      Vec entered, jam;
      model.Terms(t, &entered, &jam);
      const Mask free = hn::Le(entered, jam);
      const Vec vertical = hn::Sub(model.Arrivals(at), model.Departures(at));
      const Vec e =
          hn::Mul(Set(d, k.dt[row + p]),
                  hn::Sub(hn::Max(zero, hn::Add(vertical, g[p])), vertical));
      const Mask use = hn::And(free, hn::Lt(Set(d, at), clear_s));
      extra = hn::Add(extra, hn::IfThenElseZero(use, e));
    }
  }
  o.delay = hn::Max(zero, hn::Add(delay, extra));
  return o;
}

void NewellQuantitiesBatchImpl(
    const NewellQuantityConstants& k, const double* HWY_RESTRICT v_n,
    const double* HWY_RESTRICT v_s, const double* HWY_RESTRICT r0, int count,
    double* HWY_RESTRICT max_queue_m, double* HWY_RESTRICT delay_veh_s,
    double* HWY_RESTRICT end_residual_veh, double* HWY_RESTRICT departures_veh,
    double* HWY_RESTRICT oversaturated) {
  HWY_ALIGN float res[kNewellQuantitiesMaxSamples * kMaxLanes];
  const double* in[3] = {v_n, v_s, r0};
  double* to[5] = {max_queue_m, delay_veh_s, end_residual_veh, departures_veh,
                   oversaturated};
  lane_batches::ForEachFloatVector<3, 5>(
      D(), count, in, to, [&](const Vec* x, Vec* y) {
        const Out o = Chunk(k, x[0], x[1], x[2], res);
        y[0] = o.queue;
        y[1] = o.delay;
        y[2] = o.residual;
        y[3] = o.departures;
        y[4] = o.over;
      });
}

}  // namespace HWY_NAMESPACE
}  // namespace d2tsc
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace d2tsc {

HWY_EXPORT(NewellQuantitiesBatchImpl);

void NewellQuantitiesBatch(const NewellQuantityConstants& k, const double* v_n,
                           const double* v_s, const double* r0, int count,
                           double* max_queue_m, double* delay_veh_s,
                           double* end_residual_veh, double* departures_veh,
                           double* oversaturated) {
  HWY_DYNAMIC_DISPATCH(NewellQuantitiesBatchImpl)
  (k, v_n, v_s, r0, count, max_queue_m, delay_veh_s, end_residual_veh,
   departures_veh, oversaturated);
}

}  // namespace d2tsc
#endif  // HWY_ONCE
