// GpKernels: the GP factor's two products that run inside the sampler (the
// quadratic form of the likelihood and the smoother's rows for the realised
// delay), compiled for every x86 vector width Google Highway knows (AVX-512,
// AVX2, SSE4, SSSE3 and a scalar fallback) and picked at run time for the
// CPU, so that one binary runs at full width on every node of a cluster.
//
// Every target does the same arithmetic per row (the same partial sums in
// the same order, each a fused multiply-add where the target has one), so
// AVX2 and AVX-512 give identical bits; SSE4, SSSE3 and the scalar target
// have no FMA and differ in the last bits (gp_kernels_test.cc states the
// tolerance).
#ifndef D2TSC_ESTIMATION_MODEL_GP_KERNELS_H_
#define D2TSC_ESTIMATION_MODEL_GP_KERNELS_H_

#include <cstdint>
#include <string>
#include <vector>

namespace d2tsc::gp_kernels {

// Doubles per block side of the stored L^{-1} (one AVX-512 register).
constexpr int kBlock = 8;

// ||L^{-1} r||^2 of the lower-triangular L^{-1} stored as 8x8 blocks (I, J),
// J <= I, row block after row block, each column-major; `residual` holds
// 8 * blocks doubles (zero padding past the samples).
double WhitenedSquaredNorm(const double* blocks, int blocks_per_side,
                           const double* residual);

// Rows 0..rows-1 of S r for the column-major S of `stride` rows (a multiple
// of 8, zero past the samples) and n columns; out gets `rows` rounded up to
// a multiple of 8 doubles.
void SmoothPrefix(const double* smoother, int stride, int n,
                  const double* residual, int rows, double* out);

// The target the dispatcher uses on this CPU ("AVX3" is AVX-512).
std::string ActiveTarget();
// Every target compiled into the binary that this CPU can run, best first
// (Highway's bits, for hwy::SetSupportedTargetsForTest in tests).
std::vector<std::int64_t> RunnableTargets();
std::string TargetName(std::int64_t target);
// RunnableTargets' names, space-separated ("AVX3 AVX2 SSE4 ...").
std::string RunnableTargetNames();
// Dispatches to `name` (a TargetName, "AVX2" say) and the targets below it
// only: for checking that a binary gives the same results on a smaller
// machine. False, and nothing changed, when this CPU cannot run it or the
// binary has no such target.
bool LimitToTarget(const std::string& name);
// Reads D2TSC_SIMD_TARGET from the environment and, when set, limits the
// dispatch to it; throws std::runtime_error naming the value if it cannot.
void LimitToTargetFromEnvironment();

}  // namespace d2tsc::gp_kernels

#endif  // D2TSC_ESTIMATION_MODEL_GP_KERNELS_H_
