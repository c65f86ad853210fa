// Compiled once per Highway target: foreach_target.h includes this file
// again for each, and the HWY_ONCE part at the end dispatches.
#include "estimation/inference/newell_density_batch.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#ifndef HWY_COMPILE_ALL_ATTAINABLE
#define HWY_COMPILE_ALL_ATTAINABLE
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "estimation/inference/newell_density_batch.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
// After highway.h: they are compiled once per target too.
#include <hwy/contrib/math/math-inl.h>

#include "estimation/inference/lane_batches-inl.h"
#include "estimation/inference/newell_lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace d2tsc {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Single precision: twice the lanes of a double vector. The log density
// is a sum of a few hundred terms of order one, so its rounding (about
// 1e-5 of its scale) is far below what moves an acceptance.
using D = hn::ScalableTag<float>;
using Vec = hn::Vec<D>;

constexpr double kLogSqrt2Pi = 0.91893853320467274178;
// Samples per lane-cycle the stack scratch holds; longer cycles are split
// by the caller's scalar path (NewellCycleDensity::EvaluateBatch).
constexpr int kMaxSamples = kNewellBatchMaxSamples;
constexpr int kMaxLanes = HWY_MAX_BYTES / sizeof(float);

// log(exp a + exp b + exp c) with the largest term's exp taken as exactly
// 1; -infinity terms (absent components) add nothing. Exp is 0 below
// -104, so a -infinity difference needs no special case.
HWY_INLINE Vec LogSumExp3(D d, Vec a, Vec b, Vec c) {
  const Vec top = hn::Max(hn::Max(a, b), c);
  const Vec lo = hn::Min(hn::Min(a, b), c);
  // The middle term: the sum less the other two, without its rounding:
  // select it instead.
  const Vec mid = hn::Max(hn::Min(a, b), hn::Min(hn::Max(a, b), c));
  const Vec rest =
      hn::Add(hn::Exp(d, hn::Sub(mid, top)), hn::Exp(d, hn::Sub(lo, top)));
  return hn::Add(top, hn::Log1p(d, rest));
}

HWY_INLINE Vec LogSumExp2(D d, Vec a, Vec b) {
  const Vec top = hn::Max(a, b);
  const Vec lo = hn::Min(a, b);
  return hn::Add(top, hn::Log1p(d, hn::Exp(d, hn::Sub(lo, top))));
}

// log_c - (x - mean)^2 inv_2var.
HWY_INLINE Vec Gauss(D d, double log_c, double mean, double inv_2var, Vec x) {
  const Vec z = hn::Sub(x, hn::Set(d, static_cast<float>(mean)));
  return hn::NegMulAdd(hn::Mul(z, z), hn::Set(d, static_cast<float>(inv_2var)),
                       hn::Set(d, static_cast<float>(log_c)));
}

HWY_INLINE Vec Set(D d, double x) { return hn::Set(d, static_cast<float>(x)); }

// One vector of thetas.
HWY_INLINE Vec Chunk(const NewellDensityConstants& k, Vec v, Vec s, Vec r0,
                     float* HWY_RESTRICT res) {
  const D d;
  const size_t lanes = hn::Lanes(d);
  const Vec zero = hn::Zero(d), one = hn::Set(d, 1.0f);
  const newell_lanes::Curves<D> model(k.curves, v, s, r0);
  for (int i = 0; i < k.n; ++i)
    hn::Store(hn::Sub(hn::Set(d, k.y[i]), model.Count(k.t[i])), d,
              res + i * lanes);
  // |L^{-1} r|^2: rows four at a time, so that four independent sums hide
  // the FMA latency; each row sums its columns in order.
  Vec sq0 = zero, sq1 = zero, sq2 = zero, sq3 = zero;
  const int n = k.n;
  const float* w = k.whiten;
  int row = 0;
  for (; row + 4 <= n; row += 4) {
    Vec a0 = zero, a1 = zero, a2 = zero, a3 = zero;
    for (int j = 0; j <= row; ++j) {
      const Vec r = hn::Load(d, res + j * lanes);
      const float* col = w + static_cast<size_t>(j) * n + row;
      a0 = hn::MulAdd(hn::Set(d, col[0]), r, a0);
      a1 = hn::MulAdd(hn::Set(d, col[1]), r, a1);
      a2 = hn::MulAdd(hn::Set(d, col[2]), r, a2);
      a3 = hn::MulAdd(hn::Set(d, col[3]), r, a3);
    }
    for (int j = row + 1; j < row + 4; ++j) {
      const Vec r = hn::Load(d, res + j * lanes);
      const float* col = w + static_cast<size_t>(j) * n + row;
      if (j <= row + 1) a1 = hn::MulAdd(hn::Set(d, col[1]), r, a1);
      if (j <= row + 2) a2 = hn::MulAdd(hn::Set(d, col[2]), r, a2);
      a3 = hn::MulAdd(hn::Set(d, col[3]), r, a3);
    }
    sq0 = hn::MulAdd(a0, a0, sq0);
    sq1 = hn::MulAdd(a1, a1, sq1);
    sq2 = hn::MulAdd(a2, a2, sq2);
    sq3 = hn::MulAdd(a3, a3, sq3);
  }
  for (; row < n; ++row) {
    Vec a = zero;
    for (int j = 0; j <= row; ++j)
      a = hn::MulAdd(hn::Set(d, w[static_cast<size_t>(j) * n + row]),
                     hn::Load(d, res + j * lanes), a);
    sq0 = hn::MulAdd(a, a, sq0);
  }
  const Vec sq = hn::Add(hn::Add(sq0, sq1), hn::Add(sq2, sq3));
  Vec lp = hn::NegMulAdd(hn::Set(d, 0.5f), sq, Set(d, k.log_normaliser));
  // The cycle's departures around the split flow.
  Vec vg, cycle_dep;
  hn::Mask<D> clears;
  model.Discharge(&vg, &clears, &cycle_dep);
  const Vec z =
      hn::Div(hn::Sub(cycle_dep, Set(d, k.flow_veh)), Set(d, k.flow_sd_veh));
  lp = hn::Add(lp, hn::NegMulAdd(hn::Set(d, 0.5f), hn::Mul(z, z),
                                 Set(d, -k.flow_log_sd - kLogSqrt2Pi)));
  // Priors. At v_n = 0 only the arrivals' uniform floor is left.
  const Vec uniform = Set(d, k.arrival_uniform);
  const auto positive = hn::Gt(v, zero);
  const Vec lx = hn::Log(d, hn::IfThenElse(positive, v, one));
  const Vec arrival = hn::Sub(
      Gauss(d, k.arrival_log_c, k.arrival_mean, k.arrival_inv_2var, lx), lx);
  const Vec lv =
      hn::IfThenElse(positive, LogSumExp2(d, arrival, uniform), uniform);
  const Vec ls =
      Gauss(d, k.saturation_log_c, k.saturation_mean, k.saturation_inv_2var, s);
  const Vec lr = LogSumExp3(
      d, Gauss(d, k.spike_log_c, k.spike_mean, k.spike_inv_2var, r0),
      Gauss(d, k.residual_log_c, k.residual_mean, k.residual_inv_2var, r0),
      Set(d, k.residual_uniform));
  return hn::Add(lp, hn::Add(hn::Add(lv, ls), lr));
}

void NewellLogDensityBatchImpl(const NewellDensityConstants& k,
                               const double* HWY_RESTRICT v_n,
                               const double* HWY_RESTRICT v_s,
                               const double* HWY_RESTRICT r0, int count,
                               double* HWY_RESTRICT out) {
  HWY_ALIGN float res[kMaxSamples * kMaxLanes];
  const double* in[3] = {v_n, v_s, r0};
  double* to[1] = {out};
  lane_batches::ForEachFloatVector<3, 1>(
      D(), count, in, to,
      [&](const Vec* x, Vec* y) { y[0] = Chunk(k, x[0], x[1], x[2], res); });
}

}  // namespace HWY_NAMESPACE
}  // namespace d2tsc
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace d2tsc {

HWY_EXPORT(NewellLogDensityBatchImpl);

void NewellLogDensityBatch(const NewellDensityConstants& k, const double* v_n,
                           const double* v_s, const double* r0, int count,
                           double* out) {
  HWY_DYNAMIC_DISPATCH(NewellLogDensityBatchImpl)(k, v_n, v_s, r0, count, out);
}

}  // namespace d2tsc
#endif  // HWY_ONCE
