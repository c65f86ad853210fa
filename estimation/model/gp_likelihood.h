// GpLikelihood: the Gaussian-process likelihood of DESIGN.md §6,
//   x^n = xi(theta) + e,  e ~ N(0, K),
//   K_ij = h_0 exp(-((t_i - t_j)/lambda)^2) + eta^2 delta_ij.
// K depends only on the timestamps, not on theta, so it is factored once per
// timestamp pattern (GpFactorCache) and each evaluation is one product with
// the precomputed L^{-1}, stored as its lower-triangular 8x8 blocks one after
// another: every block is a run of full vector registers, and the blocks
// above the diagonal, 40% of a dense product at n = 36, are never touched
// (measured faster than a dense K^{-1} product, a triangular solve, or a
// row-packed L^{-1}, which needs horizontal sums):
//   log p = -0.5 |L^{-1} r|^2 - sum log L_ii - n/2 log(2 pi),  K = L L'.
#ifndef D2TSC_ESTIMATION_MODEL_GP_LIKELIHOOD_H_
#define D2TSC_ESTIMATION_MODEL_GP_LIKELIHOOD_H_

#include <Eigen/Core>
#include <map>
#include <memory>
#include <vector>

namespace d2tsc {

// The smooth part of the kernel: the paper's squared exponential
// exp(-(d/lambda)^2), or the exponential exp(-|d|/lambda) (Ornstein-
// Uhlenbeck), whose heavier tail matches count residuals that stay
// correlated for tens of seconds (a queued vehicle too many stays).
enum class GpKernelShape { kSquaredExponential, kExponential };

struct GpKernelOptions {
  // h_0: variance of the smooth (correlated) part, veh^2 (paper: 0.5).
  double h0 = 0.5;
  // eta: standard deviation of the white part, veh (paper: 1).
  double eta = 1.0;
  // lambda in seconds. The paper's "lambda = 2" counts sampling intervals:
  // 2 x 5 s = 10 s.
  double length_scale_s = 10.0;
  GpKernelShape shape = GpKernelShape::kSquaredExponential;

  void Validate() const;  // throws OptionError naming the field
};

// The factored kernel of one timestamp pattern.
class GpFactor {
 public:
  // t: sample times (any origin; only differences matter).
  GpFactor(const std::vector<double>& t, const GpKernelOptions& options);

  int size() const { return static_cast<int>(whiten_.rows()); }
  // size() rounded up to a multiple of 8, the block size of the stored
  // L^{-1}; residuals are passed zero-padded to this length.
  int padded_size() const { return padded_; }
  // log N(residual; 0, K). `residual` must hold padded_size() doubles, its
  // padding zero.
  double LogDensity(const double* residual) const;
  // Writes L^{-1} residual (whitened residual) into out.
  void Whiten(const double* residual, double* out) const;
  double log_normaliser() const { return log_normaliser_; }
  const Eigen::MatrixXd& whitening() const { return whiten_; }
  // L^{-1} in single precision, column-major: the batch density's copy
  // (inference/newell_density_batch.h), twice the SIMD lanes of the double.
  const std::vector<float>& whitening_f32() const { return whiten_f32_; }
  // The Cholesky factor L of K (for drawing correlated noise).
  const Eigen::MatrixXd& cholesky() const { return chol_; }
  // S = I - eta^2 K^{-1}: the posterior mean of the smooth (correlated)
  // part of the residual at the sample times is S r, the part of the
  // model's misfit that is signal (vehicles the mean curve does not place
  // where they were) rather than white noise. Writes rows 0..rows-1 of
  // S residual to out, which must hold `rows` rounded up to a multiple of
  // 8 doubles (the last block is written whole).
  void SmoothPrefix(const double* residual, int rows, double* out) const;
  // S itself, size() columns, its rows zero-padded to padded_size().
  const Eigen::MatrixXd& smoother() const { return smoother_; }
  // S in single precision, laid out as smoother() (the batch quantities').
  const std::vector<float>& smoother_f32() const { return smoother_f32_; }

 private:
  Eigen::MatrixXd chol_;
  Eigen::MatrixXd whiten_;  // L^{-1}, lower triangular
  std::vector<float> whiten_f32_;
  Eigen::MatrixXd smoother_;  // S, zero rows up to padded_
  std::vector<float> smoother_f32_;
  // Blocks (I, J), J <= I, of the zero-padded L^{-1}, row block after row
  // block, each 8x8 column-major; 64-byte aligned.
  Eigen::VectorXd whiten_blocks_;
  int padded_ = 0;
  double log_normaliser_ = 0.0;
};

// Shares factors between cycles with the same sampling pattern. Not thread
// safe for Get(); fill it before fitting in parallel, then only read.
class GpFactorCache {
 public:
  explicit GpFactorCache(const GpKernelOptions& options) : options_(options) {}
  const GpFactor& Get(const std::vector<double>& t);
  int patterns() const { return static_cast<int>(factors_.size()); }

 private:
  GpKernelOptions options_;
  std::map<std::vector<long long>, std::unique_ptr<GpFactor>> factors_;
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_MODEL_GP_LIKELIHOOD_H_
