// Compiled once per Highway target: foreach_target.h includes this file
// again for each, and the HWY_ONCE part at the end dispatches.
#include "estimation/inference/copula_proposal_batch.h"

#include <cmath>
#include <cstddef>
#include <cstdint>

#ifndef HWY_COMPILE_ALL_ATTAINABLE
#define HWY_COMPILE_ALL_ATTAINABLE
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "estimation/inference/copula_proposal_batch.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
// After highway.h: it is compiled once per target too.
#include <hwy/contrib/math/math-inl.h>

#include "estimation/inference/lane_batches-inl.h"

HWY_BEFORE_NAMESPACE();
namespace d2tsc {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using DI = hn::RebindToSigned<D>;
using Vec = hn::Vec<D>;
using Mask = hn::Mask<D>;

// Value(d, z) with its log slope (CopulaProposal::Value), and whether the
// value had to be moved inside the box.
HWY_INLINE Vec Value(const CopulaBatchView& q, int dim, Vec z, Vec* log_slope,
                     Mask* moved) {
  const D d;
  const DI di;
  const CopulaBatchView::Marginal& g = q.marginal[dim];
  const int top = q.knots - 1;
  const Vec from_z0 = hn::Sub(z, hn::Set(d, q.z0));
  const Vec u = hn::Mul(from_z0, hn::Set(d, q.inv_dz));
  // Low tail: lower + gap exp((z - z0) / rate), its log slope
  // log(rate / gap) - (z - z0) / rate (gap / rate is the tail's slope).
  const Vec t_low = hn::Mul(from_z0, hn::Set(d, g.inv_rate_low));
  const Vec low = hn::MulAdd(hn::Set(d, g.x[0] - g.lower), hn::Exp(d, t_low),
                             hn::Set(d, g.lower));
  const Vec low_slope =
      hn::Sub(hn::Set(d, g.log_rate_low - g.log_gap_low), t_low);
  // High tail: upper - gap exp(-(z - z_top) / rate), its log slope
  // log(rate / gap) + (z - z_top) / rate.
  const double z_top = q.z0 + top * q.dz;
  const Vec t_high =
      hn::Mul(hn::Sub(z, hn::Set(d, z_top)), hn::Set(d, g.inv_rate_high));
  const Vec high =
      hn::NegMulAdd(hn::Set(d, g.upper - g.x[top]), hn::Exp(d, hn::Neg(t_high)),
                    hn::Set(d, g.upper));
  const Vec high_slope =
      hn::Add(hn::Set(d, g.log_rate_high - g.log_gap_high), t_high);
  // Inside: the segment's linear map, its knots gathered.
  const Vec seg =
      hn::Min(hn::Floor(hn::Max(u, hn::Zero(d))), hn::Set(d, top - 1));
  const auto k = hn::ConvertTo(di, seg);
  const Vec xk = hn::GatherIndex(d, g.x, k);
  const Vec xk1 = hn::GatherIndex(d, g.x + 1, k);
  const Vec inner = hn::MulAdd(hn::Sub(u, seg), hn::Sub(xk1, xk), xk);
  const Vec inner_slope = hn::GatherIndex(d, g.log_slope, k);
  const Mask is_low = hn::Le(u, hn::Zero(d));
  const Mask is_high = hn::Ge(u, hn::Set(d, top));
  const Vec v =
      hn::IfThenElse(is_low, low, hn::IfThenElse(is_high, high, inner));
  *log_slope = hn::IfThenElse(is_low, low_slope,
                              hn::IfThenElse(is_high, high_slope, inner_slope));
  const Vec inside = hn::Min(hn::Max(v, hn::Set(d, g.lower + g.margin)),
                             hn::Set(d, g.upper - g.margin));
  *moved = hn::Or(*moved, hn::Ne(inside, v));
  return inside;
}

// log of the component's normal density at z: log_norm - |C^{-1} z|^2 / 2.
HWY_INLINE Vec Component(const CopulaBatchView& q, int c, Vec z0, Vec z1,
                         Vec z2) {
  const D d;
  const double* m = q.chol_inv[c];
  const Vec w0 = hn::Mul(hn::Set(d, m[0]), z0);
  const Vec w1 =
      hn::MulAdd(hn::Set(d, m[4]), z1, hn::Mul(hn::Set(d, m[3]), z0));
  const Vec w2 = hn::MulAdd(
      hn::Set(d, m[8]), z2,
      hn::MulAdd(hn::Set(d, m[7]), z1, hn::Mul(hn::Set(d, m[6]), z0)));
  const Vec sq = hn::MulAdd(w2, w2, hn::MulAdd(w1, w1, hn::Mul(w0, w0)));
  return hn::NegMulAdd(hn::Set(d, 0.5), sq, hn::Set(d, q.log_norm[c]));
}

HWY_INLINE void Chunk(const CopulaBatchView& q, Vec pick, Vec n0, Vec n1,
                      Vec n2, Vec* x0, Vec* x1, Vec* x2, Vec* log_q) {
  const D d;
  const Mask wide = hn::Lt(pick, hn::Set(d, q.wide_share));
  auto entry = [&](int i) {
    return hn::IfThenElse(wide, hn::Set(d, q.chol[1][i]),
                          hn::Set(d, q.chol[0][i]));
  };
  const Vec z0 = hn::Mul(entry(0), n0);
  const Vec z1 = hn::MulAdd(entry(4), n1, hn::Mul(entry(3), n0));
  const Vec z2 =
      hn::MulAdd(entry(8), n2, hn::MulAdd(entry(7), n1, hn::Mul(entry(6), n0)));
  Mask moved = hn::Lt(pick, hn::Zero(d));  // none
  Vec s0, s1, s2;
  *x0 = Value(q, 0, z0, &s0, &moved);
  *x1 = Value(q, 1, z1, &s1, &moved);
  *x2 = Value(q, 2, z2, &s2, &moved);
  Vec score = Component(q, 0, z0, z1, z2);
  if (q.wide_share > 0.0) {
    const Vec b = Component(q, 1, z0, z1, z2);
    const Vec top = hn::Max(score, b);
    score =
        hn::Add(top, hn::Log1p(d, hn::Exp(d, hn::Sub(hn::Min(score, b), top))));
  }
  const Vec lq = hn::Add(score, hn::Add(hn::Add(s0, s1), s2));
  *log_q = hn::IfThenElse(moved, hn::Set(d, NAN), lq);
}

void CopulaDrawBatchImpl(const CopulaBatchView& q,
                         const double* HWY_RESTRICT pick,
                         const double* HWY_RESTRICT n0,
                         const double* HWY_RESTRICT n1,
                         const double* HWY_RESTRICT n2, int count,
                         double* HWY_RESTRICT x0, double* HWY_RESTRICT x1,
                         double* HWY_RESTRICT x2, double* HWY_RESTRICT log_q) {
  const double* in[4] = {pick, n0, n1, n2};
  double* to[4] = {x0, x1, x2, log_q};
  lane_batches::ForEachVector<4, 4>(
      D(), count, in, to, [&](const Vec* x, Vec* y) {
        Chunk(q, x[0], x[1], x[2], x[3], &y[0], &y[1], &y[2], &y[3]);
      });
}

}  // namespace HWY_NAMESPACE
}  // namespace d2tsc
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace d2tsc {

HWY_EXPORT(CopulaDrawBatchImpl);

void CopulaDrawBatch(const CopulaBatchView& q, const double* pick,
                     const double* n0, const double* n1, const double* n2,
                     int count, double* x0, double* x1, double* x2,
                     double* log_q) {
  HWY_DYNAMIC_DISPATCH(CopulaDrawBatchImpl)
  (q, pick, n0, n1, n2, count, x0, x1, x2, log_q);
}

}  // namespace d2tsc
#endif  // HWY_ONCE
