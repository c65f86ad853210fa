// ForEachVector: the loop every batch kernel runs (copula_proposal_batch;
// ForEachFloatVector for newell_density_batch and newell_quantities_batch):
// `count` items read from In arrays a vector at a time, `chunk` maps them
// to Out vectors, which are written back. The last, partial vector's empty
// lanes repeat its first item, and only its real lanes are written. Included
// once per Highway target by each kernel (the toggle below), after
// <hwy/highway.h>.
#if defined(D2TSC_ESTIMATION_INFERENCE_LANE_BATCHES_INL_H_) == \
    defined(HWY_TARGET_TOGGLE)
#ifdef D2TSC_ESTIMATION_INFERENCE_LANE_BATCHES_INL_H_
#undef D2TSC_ESTIMATION_INFERENCE_LANE_BATCHES_INL_H_
#else
#define D2TSC_ESTIMATION_INFERENCE_LANE_BATCHES_INL_H_
#endif

#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace d2tsc {
namespace HWY_NAMESPACE {
namespace lane_batches {
namespace hn = hwy::HWY_NAMESPACE;

// chunk(const Vec* in, Vec* out): In vectors in, Out vectors out.
template <int In, int Out, class D, class F>
HWY_INLINE void ForEachVector(D d, int count, const double* const* in,
                              double* const* out, const F& chunk) {
  using Vec = hn::Vec<D>;
  constexpr int kMaxLanes = HWY_MAX_BYTES / sizeof(double);
  const int lanes = static_cast<int>(hn::Lanes(d));
  Vec x[In], y[Out];
  int i = 0;
  for (; i + lanes <= count; i += lanes) {
    for (int a = 0; a < In; ++a) x[a] = hn::LoadU(d, in[a] + i);
    chunk(x, y);
    for (int b = 0; b < Out; ++b) hn::StoreU(y[b], d, out[b] + i);
  }
  if (i == count) return;
  HWY_ALIGN double buffer[kMaxLanes];
  for (int a = 0; a < In; ++a) {
    for (int l = 0; l < lanes; ++l)
      buffer[l] = in[a][i + l < count ? i + l : i];
    x[a] = hn::Load(d, buffer);
  }
  chunk(x, y);
  for (int b = 0; b < Out; ++b) {
    hn::Store(y[b], d, buffer);
    for (int l = 0; i + l < count; ++l) out[b][i + l] = buffer[l];
  }
}

// The same over float vectors (a kernel that computes in single
// precision, twice the lanes): the doubles are converted a piece at a
// time, and the results converted back.
template <int In, int Out, class DF, class F>
HWY_INLINE void ForEachFloatVector(DF d, int count, const double* const* in,
                                   double* const* out, const F& chunk) {
  using Vec = hn::Vec<DF>;
  const int lanes = static_cast<int>(hn::Lanes(d));
  constexpr int kPiece = 256;  // a multiple of every target's lanes
  HWY_ALIGN float x[In][kPiece], y[Out][kPiece];
  Vec xv[In], yv[Out];
  for (int first = 0; first < count; first += kPiece) {
    const int len = count - first < kPiece ? count - first : kPiece;
    const int padded = (len + lanes - 1) / lanes * lanes;
    const int last = first + (len - 1) / lanes * lanes;
    for (int a = 0; a < In; ++a)
      for (int i = 0; i < padded; ++i)
        x[a][i] = static_cast<float>(in[a][i < len ? first + i : last]);
    for (int i = 0; i < padded; i += lanes) {
      for (int a = 0; a < In; ++a) xv[a] = hn::Load(d, x[a] + i);
      chunk(xv, yv);
      for (int b = 0; b < Out; ++b) hn::Store(yv[b], d, y[b] + i);
    }
    for (int b = 0; b < Out; ++b)
      for (int i = 0; i < len; ++i) out[b][first + i] = y[b][i];
  }
}

}  // namespace lane_batches
}  // namespace HWY_NAMESPACE
}  // namespace d2tsc
HWY_AFTER_NAMESPACE();

#endif  // D2TSC_ESTIMATION_INFERENCE_LANE_BATCHES_INL_H_
