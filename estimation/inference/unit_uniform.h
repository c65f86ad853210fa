// A uniform draw on [0, 1) from a 64-bit engine, for the samplers' hot
// loops.
#ifndef D2TSC_ESTIMATION_INFERENCE_UNIT_UNIFORM_H_
#define D2TSC_ESTIMATION_INFERENCE_UNIT_UNIFORM_H_

#include <cstdint>

namespace d2tsc {

// The top 53 bits of one output, scaled: every value k / 2^53. Boost's
// uniform_01 converts the whole unsigned 64-bit word to double, which
// without AVX-512 is a branch on its top bit that mispredicts half the
// time (6.4 ns a draw against 1.3 ns, x86-64-v3); the copula sampler takes
// two a step.
template <typename Engine>
inline double UnitUniform(Engine& rng) {
  static_assert(Engine::min() == 0 && Engine::max() == ~std::uint64_t{0},
                "needs an engine of full 64-bit words");
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_UNIT_UNIFORM_H_
