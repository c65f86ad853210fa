#include "estimation/model/gp_likelihood.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>

#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {
constexpr int kBlock = 8;  // doubles per block side: one AVX-512 register
}  // namespace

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
  smoother_ = Eigen::MatrixXd::Identity(n, n) -
              o.eta * o.eta * (whiten_.transpose() * whiten_);
  double log_det_half = 0.0;
  for (int i = 0; i < n; ++i) log_det_half += std::log(chol_(i, i));
  log_normaliser_ = -log_det_half - 0.5 * n * std::log(2.0 * std::numbers::pi);
  padded_ = (n + kBlock - 1) / kBlock * kBlock;
  const int blocks = padded_ / kBlock;
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(padded_, padded_);
  w.topLeftCorner(n, n) = whiten_;
  whiten_blocks_.resize(static_cast<Eigen::Index>(blocks) * (blocks + 1) / 2 *
                        kBlock * kBlock);
  padded_smoother_ = Eigen::MatrixXd::Zero(padded_, n);
  padded_smoother_.topRows(n) = smoother_;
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

double GpFactor::LogDensity(const double* residual) const {
  using Block = Eigen::Matrix<double, kBlock, 1>;
  const int blocks = padded_ / kBlock;
  const double* a = whiten_blocks_.data();
  Block sq = Block::Zero();
  for (int bi = 0; bi < blocks; ++bi) {
    // Row block bi of L^{-1} r, one broadcast-and-FMA per column, spread
    // over four accumulators: one chain of dependent FMAs would leave the
    // FMA units waiting on latency.
    Block acc[4] = {Block::Zero(), Block::Zero(), Block::Zero(), Block::Zero()};
    for (int bj = 0; bj <= bi; ++bj) {
      const double* r = residual + bj * kBlock;
      for (int col = 0; col < kBlock; ++col, a += kBlock)
        acc[col % 4] += Eigen::Map<const Block, Eigen::Aligned64>(a) * r[col];
    }
    const Block w = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    sq += w.cwiseProduct(w);
  }
  // A scalar sum: Eigen's AVX-512 reduction trips a false GCC 12
  // -Wuninitialized warning in _mm512_extractf64x4_pd.
  double total = 0.0;
  for (int k = 0; k < kBlock; ++k) total += sq[k];
  return log_normaliser_ - 0.5 * total;
}

void GpFactor::SmoothPrefix(const double* residual, int rows,
                            double* out) const {
  using Block = Eigen::Matrix<double, kBlock, 1>;
  const int n = size();
  const double* s = padded_smoother_.data();
  const int stride = padded_;
  for (int b = 0; b * kBlock < rows; ++b) {
    // The block's rows of S r accumulate column by column over four named
    // accumulators, so that they stay in registers (an indexed array of
    // them went through memory on every FMA).
    Block a0 = Block::Zero(), a1 = Block::Zero(), a2 = Block::Zero(),
          a3 = Block::Zero();
    const double* col = s + b * kBlock;
    auto column = [&](int j) {
      return Eigen::Map<const Block>(col + static_cast<size_t>(j) * stride);
    };
    int j = 0;
    for (; j + 4 <= n; j += 4) {
      a0 += column(j) * residual[j];
      a1 += column(j + 1) * residual[j + 1];
      a2 += column(j + 2) * residual[j + 2];
      a3 += column(j + 3) * residual[j + 3];
    }
    for (; j < n; ++j) a0 += column(j) * residual[j];
    Eigen::Map<Block>(out + b * kBlock) = (a0 + a1) + (a2 + a3);
  }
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
