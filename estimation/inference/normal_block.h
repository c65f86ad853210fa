// NormalBlock: standard normal draws for the samplers' hot loops, made a
// block at a time by the Box-Muller transform in SIMD lanes (Highway's log,
// sin and cos) from a 64-bit engine's words. Boost's ziggurat took 3.6 ns a
// draw, a third of it the engine; the copula sampler takes three a step.
#ifndef D2TSC_ESTIMATION_INFERENCE_NORMAL_BLOCK_H_
#define D2TSC_ESTIMATION_INFERENCE_NORMAL_BLOCK_H_

#include <cstdint>

namespace d2tsc {

class NormalBlock {
 public:
  static constexpr int kSize = 128;  // draws per block, from kSize words

  // The next draw. An empty block is refilled from kSize words of `rng`,
  // so the draws are a pure function of the engine's stream and of when
  // the block was last refilled.
  template <typename Engine>
  double operator()(Engine& rng) {
    if (next_ == kSize) {
      std::uint64_t words[kSize];
      for (std::uint64_t& w : words) w = rng();
      Fill(words, z_);
      next_ = 0;
    }
    return z_[next_++];
  }

  // The block of kSize words gives: u_i = (top 53 bits of words[i] + 1) /
  // 2^53 in (0, 1], t_i = the top 53 bits of words[i + kSize / 2] / 2^53
  // in [0, 1), and for i < kSize / 2 the pair z_i = r cos(2 pi t_i - pi),
  // z_{i + kSize / 2} = r sin(2 pi t_i - pi) with r = sqrt(-2 log u_i).
  // The same on every SIMD target to the last bit, AVX2 and AVX-512 alike
  // (normal_block_test.cc).
  static void Fill(const std::uint64_t* words, double* z);

 private:
  alignas(64) double z_[kSize];
  int next_ = kSize;
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_NORMAL_BLOCK_H_
