#include "estimation/model/gp_likelihood.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>

#include "estimation/io/input_error.h"
#include "estimation/model/gp_kernels.h"

namespace d2tsc {
using gp_kernels::kBlock;

void GpKernelOptions::Validate() const {
  if (!(h0 >= 0.0) || !std::isfinite(h0))
    throw OptionError("h0", "must be a finite non-negative variance");
  if (!(eta > 0.0) || !std::isfinite(eta))
    throw OptionError("eta", "must be positive (it keeps K positive definite)");
  if (!(length_scale_s > 0.0) || !std::isfinite(length_scale_s))
    throw OptionError("length_scale_s", "must be positive");
}

GpFactor::GpFactor(const std::vector<double>& t, const GpKernelOptions& o) {
  const int n = static_cast<int>(t.size());
  Eigen::MatrixXd K(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double z = std::abs(t[i] - t[j]) / o.length_scale_s;
      const double smooth = o.shape == GpKernelShape::kExponential
                                ? std::exp(-z)
                                : std::exp(-z * z);
      K(i, j) = o.h0 * smooth + (i == j ? o.eta * o.eta : 0.0);
    }
  Eigen::LLT<Eigen::MatrixXd> llt(K);
  chol_ = llt.matrixL();
  whiten_ = Eigen::MatrixXd::Identity(n, n);
  llt.matrixL().solveInPlace(whiten_);
  whiten_.triangularView<Eigen::StrictlyUpper>().setZero();
  whiten_f32_.assign(whiten_.data(), whiten_.data() + whiten_.size());
  double log_det_half = 0.0;
  for (int i = 0; i < n; ++i) log_det_half += std::log(chol_(i, i));
  log_normaliser_ = -log_det_half - 0.5 * n * std::log(2.0 * std::numbers::pi);
  padded_ = (n + kBlock - 1) / kBlock * kBlock;
  const int blocks = padded_ / kBlock;
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(padded_, padded_);
  w.topLeftCorner(n, n) = whiten_;
  whiten_blocks_.resize(static_cast<Eigen::Index>(blocks) * (blocks + 1) / 2 *
                        kBlock * kBlock);
  // S = I - eta^2 K^{-1}, its rows padded to whole blocks with zeros.
  smoother_ = Eigen::MatrixXd::Zero(padded_, n);
  smoother_.topRows(n) = Eigen::MatrixXd::Identity(n, n) -
                         o.eta * o.eta * (whiten_.transpose() * whiten_);
  smoother_f32_.assign(smoother_.data(), smoother_.data() + smoother_.size());
  double* out = whiten_blocks_.data();
  for (int bi = 0; bi < blocks; ++bi)
    for (int bj = 0; bj <= bi; ++bj)
      for (int col = 0; col < kBlock; ++col)
        for (int row = 0; row < kBlock; ++row)
          *out++ = w(bi * kBlock + row, bj * kBlock + col);
}

void GpFactor::Whiten(const double* residual, double* out) const {
  const int n = size();
  Eigen::Map<const Eigen::VectorXd> r(residual, n);
  Eigen::Map<Eigen::VectorXd> w(out, n);
  w.noalias() = whiten_.triangularView<Eigen::Lower>() * r;
}

// Both products run in the SIMD kernels dispatched for the CPU.
double GpFactor::LogDensity(const double* residual) const {
  return log_normaliser_ -
         0.5 * gp_kernels::WhitenedSquaredNorm(whiten_blocks_.data(),
                                               padded_ / kBlock, residual);
}

void GpFactor::SmoothPrefix(const double* residual, int rows,
                            double* out) const {
  gp_kernels::SmoothPrefix(smoother_.data(), padded_, size(), residual, rows,
                           out);
}

const GpFactor& GpFactorCache::Get(const std::vector<double>& t) {
  std::vector<long long> key(t.size());
  for (size_t i = 0; i < t.size(); ++i)
    key[i] = std::llround((t[i] - t[0]) * 1000.0);  // ms resolution
  auto it = factors_.find(key);
  if (it == factors_.end()) {
    std::vector<double> rel(t.size());
    for (size_t i = 0; i < t.size(); ++i) rel[i] = key[i] / 1000.0;
    it = factors_.emplace(key, std::make_unique<GpFactor>(rel, options_)).first;
  }
  return *it->second;
}

}  // namespace d2tsc
