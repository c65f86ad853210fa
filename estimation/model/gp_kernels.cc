// Compiled once per Highway target: foreach_target.h includes this file
// again for each, and the HWY_ONCE part at the end dispatches.
#include "estimation/model/gp_kernels.h"

#include <cstddef>
#include <cstdlib>
#include <stdexcept>

// Every attainable x86 target, the scalar one included: a binary built for
// the baseline CPU still has the AVX2 and AVX-512 paths, and tests can run
// each of them.
#ifndef HWY_COMPILE_ALL_ATTAINABLE
#define HWY_COMPILE_ALL_ATTAINABLE
#endif
// (HWY_WANT_AVX3_DL comes from estimation/CMakeLists.txt, for every file
// that includes Highway.)
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "estimation/model/gp_kernels.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace d2tsc::gp_kernels {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
constexpr size_t kLanes = hn::MaxLanes(D());
// Vectors per 8-row block column: 1 (AVX-512), 2 (AVX2), 4 (128-bit), 8.
constexpr int kVectors = static_cast<int>(kBlock / kLanes);
using Vec = hn::Vec<D>;

double WhitenedSquaredNormImpl(const double* HWY_RESTRICT a, int blocks,
                               const double* HWY_RESTRICT r) {
  const D d;
  Vec sq[kVectors];
  for (int v = 0; v < kVectors; ++v) sq[v] = hn::Zero(d);
  for (int bi = 0; bi < blocks; ++bi) {
    // Row block bi of L^{-1} r, column by column, over four accumulators
    // (one chain of dependent FMAs would wait on their latency).
    Vec acc[4][kVectors];
    for (auto& p : acc)
      for (Vec& x : p) x = hn::Zero(d);
    for (int bj = 0; bj <= bi; ++bj) {
      const double* rb = r + bj * kBlock;
      for (int col = 0; col < kBlock; ++col, a += kBlock) {
        const Vec s = hn::Set(d, rb[col]);
        for (int v = 0; v < kVectors; ++v)
          acc[col % 4][v] =
              hn::MulAdd(hn::LoadU(d, a + v * kLanes), s, acc[col % 4][v]);
      }
    }
    for (int v = 0; v < kVectors; ++v) {
      const Vec w =
          hn::Add(hn::Add(acc[0][v], acc[1][v]), hn::Add(acc[2][v], acc[3][v]));
      sq[v] = hn::MulAdd(w, w, sq[v]);
    }
  }
  // The 8 row slots summed in row order, whatever the width.
  double lanes[kBlock];
  for (int v = 0; v < kVectors; ++v) hn::StoreU(sq[v], d, lanes + v * kLanes);
  double total = 0.0;
  for (double x : lanes) total += x;
  return total;
}

void SmoothPrefixImpl(const double* HWY_RESTRICT s, int stride, int n,
                      const double* HWY_RESTRICT r, int rows,
                      double* HWY_RESTRICT out) {
  const D d;
  for (int b = 0; b * kBlock < rows; ++b) {
    // The block's rows accumulate column by column over four partial sums
    // (column j into sum j % 4, a leftover column into the first).
    Vec acc[4][kVectors];
    for (auto& p : acc)
      for (Vec& x : p) x = hn::Zero(d);
    const double* col = s + b * kBlock;
    auto add = [&](int p, int j) {
      const Vec x = hn::Set(d, r[j]);
      const double* c = col + static_cast<size_t>(j) * stride;
      for (int v = 0; v < kVectors; ++v)
        acc[p][v] = hn::MulAdd(hn::LoadU(d, c + v * kLanes), x, acc[p][v]);
    };
    int j = 0;
    for (; j + 4 <= n; j += 4)
      for (int p = 0; p < 4; ++p) add(p, j + p);
    for (; j < n; ++j) add(0, j);
    for (int v = 0; v < kVectors; ++v)
      hn::StoreU(
          hn::Add(hn::Add(acc[0][v], acc[1][v]), hn::Add(acc[2][v], acc[3][v])),
          d, out + b * kBlock + v * kLanes);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace d2tsc::gp_kernels
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace d2tsc::gp_kernels {

HWY_EXPORT(WhitenedSquaredNormImpl);
HWY_EXPORT(SmoothPrefixImpl);

double WhitenedSquaredNorm(const double* blocks, int blocks_per_side,
                           const double* residual) {
  return HWY_DYNAMIC_DISPATCH(WhitenedSquaredNormImpl)(blocks, blocks_per_side,
                                                       residual);
}

void SmoothPrefix(const double* smoother, int stride, int n,
                  const double* residual, int rows, double* out) {
  HWY_DYNAMIC_DISPATCH(SmoothPrefixImpl)
  (smoother, stride, n, residual, rows, out);
}

std::vector<std::int64_t> RunnableTargets() {
  std::vector<std::int64_t> out;
  for (std::int64_t t = hwy::SupportedTargets() & HWY_TARGETS; t != 0;
       t &= t - 1)
    out.push_back(t & ~(t - 1));  // x86: lower bits are wider targets
  return out;
}

std::string TargetName(std::int64_t target) { return hwy::TargetName(target); }

std::string RunnableTargetNames() {
  std::string names;
  for (std::int64_t t : RunnableTargets())
    names += (names.empty() ? "" : " ") + TargetName(t);
  return names;
}

bool LimitToTarget(const std::string& name) {
  const std::vector<std::int64_t> targets = RunnableTargets();
  std::int64_t mask = 0;
  bool found = false;
  for (std::int64_t t : targets) {  // best first
    found = found || TargetName(t) == name;
    if (found) mask |= t;
  }
  if (!found) return false;
  hwy::SetSupportedTargetsForTest(mask);
  return true;
}

void LimitToTargetFromEnvironment() {
  const char* name = std::getenv("D2TSC_SIMD_TARGET");
  if (name == nullptr || *name == '\0') return;
  if (LimitToTarget(name)) return;
  throw std::runtime_error(std::string("D2TSC_SIMD_TARGET=") + name +
                           ": not a target this binary can run here (it "
                           "can: " +
                           RunnableTargetNames() + ")");
}

std::string ActiveTarget() {
  const std::vector<std::int64_t> t = RunnableTargets();
  return t.empty() ? "none" : TargetName(t.front());
}

}  // namespace d2tsc::gp_kernels
#endif  // HWY_ONCE
