// Compiled once per Highway target: foreach_target.h includes this file
// again for each, and the HWY_ONCE part at the end dispatches.
#include "estimation/inference/normal_block.h"

#include <cstddef>

#ifndef HWY_COMPILE_ALL_ATTAINABLE
#define HWY_COMPILE_ALL_ATTAINABLE
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "estimation/inference/normal_block.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
// After highway.h: compiled once per target too.
#include <hwy/contrib/math/math-inl.h>

HWY_BEFORE_NAMESPACE();
namespace d2tsc {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void FillNormalsImpl(const double* HWY_RESTRICT u, const double* HWY_RESTRICT t,
                     int pairs, double* HWY_RESTRICT z) {
  const hn::ScalableTag<double> d;
  const size_t lanes = hn::Lanes(d);
  const auto minus_two = hn::Set(d, -2.0);
  const auto two_pi = hn::Set(d, 2.0 * 3.14159265358979323846);
  const auto pi = hn::Set(d, 3.14159265358979323846);
  for (size_t i = 0; i < static_cast<size_t>(pairs); i += lanes) {
    const auto r =
        hn::Sqrt(hn::Mul(minus_two, hn::Log(d, hn::LoadU(d, u + i))));
    // An angle in [-pi, pi): the range where sin and cos need the least
    // reduction.
    const auto a = hn::MulSub(two_pi, hn::LoadU(d, t + i), pi);
    hn::StoreU(hn::Mul(r, hn::Cos(d, a)), d, z + i);
    hn::StoreU(hn::Mul(r, hn::Sin(d, a)), d, z + pairs + i);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace d2tsc
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace d2tsc {

HWY_EXPORT(FillNormalsImpl);

void NormalBlock::Fill(const std::uint64_t* words, double* z) {
  constexpr int kPairs = kSize / 2;
  // Whole multiples of every vector width: no remainder loop.
  static_assert(kPairs % 8 == 0);
  alignas(64) double u[kPairs], t[kPairs];
  for (int i = 0; i < kPairs; ++i) {
    // 53-bit integers convert exactly, and without a branch (a full
    // unsigned 64-bit word does not, on AVX2).
    u[i] = static_cast<double>(static_cast<std::int64_t>(words[i] >> 11) + 1) *
           0x1.0p-53;
    t[i] = static_cast<double>(
               static_cast<std::int64_t>(words[i + kPairs] >> 11)) *
           0x1.0p-53;
  }
  HWY_DYNAMIC_DISPATCH(FillNormalsImpl)(u, t, kPairs, z);
}

}  // namespace d2tsc
#endif  // HWY_ONCE
