// ForEachVector: the loop every batch kernel runs (newell_density_batch,
// newell_quantities_batch, copula_proposal_batch): `count` items read from
// In arrays a vector at a time, `chunk` maps them to Out vectors, which are
// written back. The last, partial vector's empty lanes repeat its first
// item, and only its real lanes are written. Included once per Highway
// target by each kernel (the toggle below), after <hwy/highway.h>.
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

}  // namespace lane_batches
}  // namespace HWY_NAMESPACE
}  // namespace d2tsc
HWY_AFTER_NAMESPACE();

#endif  // D2TSC_ESTIMATION_INFERENCE_LANE_BATCHES_INL_H_
