#include "estimation/inference/copula_proposal.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <boost/random/normal_distribution.hpp>
#include <cmath>

#include "estimation/inference/copula_proposal_batch.h"
#include "estimation/inference/mcmc_diagnostics.h"
#include "estimation/inference/radix_order.h"
#include "estimation/inference/sample_covariance.h"
#include "estimation/inference/unit_uniform.h"
#include "estimation/io/input_error.h"

namespace d2tsc {

void CopulaProposalOptions::Validate() const {
  if (!(inflation > 0.0)) throw OptionError("inflation", "must be positive");
  if (!(tail_slope_factor >= 1.0))
    throw OptionError("tail_slope_factor", "must be at least 1");
  if (!(outer_score > 0.5 && outer_score < 5.0))
    throw OptionError("outer_score", "must be in (0.5, 5)");
  if (!(wide_share >= 0.0 && wide_share < 1.0))
    throw OptionError("wide_share", "must be in [0, 1)");
  if (!(wide_factor >= 1.0))
    throw OptionError("wide_factor", "must be at least 1");
  if (knots < 3 || knots > CopulaProposal::kMaxKnots)
    throw OptionError("knots", "must be in [3, 41]");
}

std::optional<CopulaProposal> CopulaProposal::Fit(
    const std::vector<Point3>& draws, const Box& box,
    const CopulaProposalOptions& o) {
  const int m = static_cast<int>(draws.size());
  if (m < 20) return std::nullopt;
  CopulaProposal q;
  q.z0_ = -o.outer_score;
  const int knots = o.knots;
  q.knots_ = knots;
  q.dz_ = 2.0 * o.outer_score / (knots - 1);
  // Each coordinate's draws in increasing order, with the permutation: the
  // knots are quantiles of them, and their scores are found below in one
  // walk up the knots.
  thread_local RadixWorkspace radix;
  thread_local std::vector<double> raw, sorted;
  thread_local std::vector<int> order[3];
  raw.resize(m);
  sorted.resize(3 * static_cast<size_t>(m));
  for (int d = 0; d < 3; ++d) {
    for (int i = 0; i < m; ++i) raw[i] = draws[i][d];
    RadixOrder(raw.data(), m, &order[d], &radix);
    double* v = sorted.data() + static_cast<size_t>(d) * m;
    for (int k = 0; k < m; ++k) v[k] = raw[order[d][k]];
    const double range = v[m - 1] - v[0];
    const double width = box.upper[d] - box.lower[d];
    if (!(range > 1e-9 * width)) return std::nullopt;
    Marginal& g = q.marginals_[d];
    // Strictly increasing knots, so that the map can be inverted and its
    // slope is never zero (runs of repeated states make flat quantiles).
    const double min_gap = 1e-3 * range / knots;
    // The knots stay inside the box: the tails approach its bounds.
    g.lower = box.lower[d];
    g.upper = box.upper[d];
    const double margin = 1e-6 * width;
    for (int k = 0; k < knots; ++k) {
      const double z = q.z0_ + k * q.dz_;
      const double p = 0.5 * std::erfc(-z / std::sqrt(2.0));
      const double x = SortedQuantile(v, m, p);
      g.x[k] = k == 0 ? std::max(x, g.lower + margin)
                      : std::max(x, g.x[k - 1] + min_gap);
    }
    if (g.x[knots - 1] > g.upper - margin) {
      // Squeezed against the upper bound: space the knots back from it.
      g.x[knots - 1] = g.upper - margin;
      for (int k = knots - 2; k >= 0; --k)
        g.x[k] = std::min(g.x[k], g.x[k + 1] - min_gap);
      if (g.x[0] <= g.lower) return std::nullopt;
    }
    for (int k = 0; k + 1 < knots; ++k)
      g.log_slope[k] = std::log(q.dz_ / (g.x[k + 1] - g.x[k]));
    g.slope_low = o.tail_slope_factor * (g.x[1] - g.x[0]) / q.dz_;
    g.slope_high =
        o.tail_slope_factor * (g.x[knots - 1] - g.x[knots - 2]) / q.dz_;
    g.log_gap_low = std::log(g.x[0] - g.lower);
    g.log_gap_high = std::log(g.upper - g.x[knots - 1]);
    g.rate_low = (g.x[0] - g.lower) / g.slope_low;
    g.rate_high = (g.upper - g.x[knots - 1]) / g.slope_high;
    g.log_rate_low = std::log(g.rate_low);
    g.log_rate_high = std::log(g.rate_high);
  }
  // The dependence: covariance of the draws' normal scores.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  std::vector<Eigen::Vector3d> z(m);
  for (int d = 0; d < 3; ++d) {
    // Score's map at increasing values: the segment only moves up.
    const Marginal& g = q.marginals_[d];
    const double* v = sorted.data() + static_cast<size_t>(d) * m;
    const double z_top = q.z0_ + (knots - 1) * q.dz_;
    int seg = 0;
    for (int k = 0; k < m; ++k) {
      const double x = q.Inside(d, v[k]);
      double score;
      if (x <= g.x[0]) {
        score = q.z0_ + g.rate_low * (std::log(x - g.lower) - g.log_gap_low);
      } else if (x >= g.x[knots - 1]) {
        score = z_top - g.rate_high * (std::log(g.upper - x) - g.log_gap_high);
      } else {
        while (seg + 1 < knots - 1 && x >= g.x[seg + 1]) ++seg;
        score =
            q.z0_ + (seg + (x - g.x[seg]) / (g.x[seg + 1] - g.x[seg])) * q.dz_;
      }
      z[order[d][k]][d] = score;
    }
  }
  SampleCovariance(z.data(), m, &mean, &cov);
  // The marginals are standard normal by construction: keep the
  // correlations only, with a ridge against near-degenerate pilots.
  const Eigen::Vector3d sd = cov.diagonal().cwiseSqrt();
  Eigen::Matrix3d corr = cov.array() / (sd * sd.transpose()).array();
  corr.diagonal().setOnes();
  corr = (0.98 * corr + 0.02 * Eigen::Matrix3d::Identity()).eval();
  for (int c = 0; c < 2; ++c) {
    const double scale = c == 0 ? o.inflation : o.inflation * o.wide_factor;
    Eigen::LLT<Eigen::Matrix3d> llt(scale * scale * corr);
    if (llt.info() != Eigen::Success || !corr.allFinite()) return std::nullopt;
    Component& k = q.components_[c];
    k.chol = llt.matrixL();
    k.chol_inv = k.chol.triangularView<Eigen::Lower>().solve(
        Eigen::Matrix3d::Identity());
    k.log_norm = std::log(c == 0 ? 1.0 - o.wide_share : o.wide_share) -
                 1.5 * std::log(2.0 * M_PI) -
                 k.chol.diagonal().array().log().sum();
  }
  q.wide_share_ = o.wide_share;
  return q;
}

double CopulaProposal::Value(int d, double z) const {
  const Marginal& g = marginals_[d];
  const double u = (z - z0_) / dz_;
  if (u <= 0.0) {
    const double gap = g.x[0] - g.lower;
    return g.lower + gap * std::exp((z - z0_) * g.slope_low / gap);
  }
  if (u >= knots_ - 1) {
    const double gap = g.upper - g.x[knots_ - 1];
    return g.upper -
           gap * std::exp(-(u - (knots_ - 1)) * dz_ * g.slope_high / gap);
  }
  const int k = static_cast<int>(u);
  return g.x[k] + (u - k) * (g.x[k + 1] - g.x[k]);
}

double CopulaProposal::Value(int d, double z, double* log_slope) const {
  const Marginal& g = marginals_[d];
  const double u = (z - z0_) / dz_;
  // In the tails log(x - bound) is known from z, so no log is taken.
  if (u <= 0.0) {
    *log_slope = g.log_rate_low - g.log_gap_low - (z - z0_) / g.rate_low;
  } else if (u >= knots_ - 1) {
    const double z_top = z0_ + (knots_ - 1) * dz_;
    *log_slope = g.log_rate_high - g.log_gap_high + (z - z_top) / g.rate_high;
  } else {
    *log_slope = g.log_slope[static_cast<int>(u)];
  }
  return Value(d, z);
}

double CopulaProposal::Score(int d, double x, double* log_slope) const {
  const Marginal& g = marginals_[d];
  if (x <= g.x[0]) {
    const double log_gap = std::log(x - g.lower);
    *log_slope = g.log_rate_low - log_gap;
    return z0_ + g.rate_low * (log_gap - g.log_gap_low);
  }
  if (x >= g.x[knots_ - 1]) {
    const double log_gap = std::log(g.upper - x);
    *log_slope = g.log_rate_high - log_gap;
    return z0_ + (knots_ - 1) * dz_ - g.rate_high * (log_gap - g.log_gap_high);
  }
  // The segment: a branch-free count over the few inner knots (faster
  // than a binary search at these sizes).
  int k = 0;
  for (int j = 1; j < knots_ - 1; ++j) k += x >= g.x[j];
  *log_slope = g.log_slope[k];
  return z0_ + (k + (x - g.x[k]) / (g.x[k + 1] - g.x[k])) * dz_;
}

double CopulaProposal::Inside(int d, double x) const {
  const Marginal& g = marginals_[d];
  const double margin = 1e-12 * (g.upper - g.lower);
  return std::clamp(x, g.lower + margin, g.upper - margin);
}

Point3 CopulaProposal::Draw(std::mt19937_64& rng) const {
  double unused = 0.0;
  return Draw(rng, &unused);
}

Point3 CopulaProposal::Draw(std::mt19937_64& rng, double* log_density) const {
  boost::random::normal_distribution<double> normal(0.0, 1.0);
  // Named, so that the numbers are drawn in this order.
  const double pick = UnitUniform(rng);
  const double a = normal(rng), b = normal(rng), c = normal(rng);
  return DrawFrom(pick, Eigen::Vector3d(a, b, c), log_density);
}

Point3 CopulaProposal::DrawFrom(double pick, const Eigen::Vector3d& normals,
                                double* log_density) const {
  const Component& k = components_[pick < wide_share_ ? 1 : 0];
  const Eigen::Vector3d z = k.chol * normals;
  Point3 x;
  double log_jacobian = 0.0;
  bool clamped = false;
  for (int d = 0; d < 3; ++d) {
    double s = 0.0;
    const double v = Value(d, z[d], &s);
    x[d] = Inside(d, v);
    clamped |= x[d] != v;
    log_jacobian += s;
  }
  // Where a tail's exp() underflowed the draw is not Value(z): its density
  // is that of the point returned.
  *log_density = clamped ? LogDensity(x) : LogScoreDensity(z) + log_jacobian;
  return x;
}

void CopulaProposal::DrawBatch(const double* pick, const double* n0,
                               const double* n1, const double* n2, int count,
                               double* x0, double* x1, double* x2,
                               double* log_q) const {
  CopulaBatchView view;
  for (int d = 0; d < 3; ++d) {
    const Marginal& g = marginals_[d];
    CopulaBatchView::Marginal& v = view.marginal[d];
    v.x = g.x.data();
    v.log_slope = g.log_slope.data();
    v.lower = g.lower;
    v.upper = g.upper;
    v.log_gap_low = g.log_gap_low;
    v.log_gap_high = g.log_gap_high;
    v.inv_rate_low = 1.0 / g.rate_low;
    v.inv_rate_high = 1.0 / g.rate_high;
    v.log_rate_low = g.log_rate_low;
    v.log_rate_high = g.log_rate_high;
    v.margin = 1e-12 * (g.upper - g.lower);  // as Inside()
  }
  view.z0 = z0_;
  view.dz = dz_;
  view.inv_dz = 1.0 / dz_;
  view.knots = knots_;
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        view.chol[c][3 * i + j] = components_[c].chol(i, j);
        view.chol_inv[c][3 * i + j] = components_[c].chol_inv(i, j);
      }
    view.log_norm[c] = components_[c].log_norm;
  }
  view.wide_share = wide_share_;
  CopulaDrawBatch(view, pick, n0, n1, n2, count, x0, x1, x2, log_q);
  for (int i = 0; i < count; ++i)
    if (std::isnan(log_q[i]))
      log_q[i] = LogDensity(Point3(x0[i], x1[i], x2[i]));
}

double CopulaProposal::LogScoreDensity(const Eigen::Vector3d& z) const {
  const double a = components_[0].log_norm -
                   0.5 * (components_[0].chol_inv * z).squaredNorm();
  if (wide_share_ <= 0.0) return a;
  const double b = components_[1].log_norm -
                   0.5 * (components_[1].chol_inv * z).squaredNorm();
  const double top = std::max(a, b);
  return top + std::log1p(std::exp(std::min(a, b) - top));
}

double CopulaProposal::LogDensity(const Point3& x) const {
  Eigen::Vector3d z;
  double log_jacobian = 0.0;
  for (int d = 0; d < 3; ++d) {
    const Marginal& g = marginals_[d];
    if (!(x[d] > g.lower && x[d] < g.upper)) return -INFINITY;
    double s = 0.0;
    z[d] = Score(d, x[d], &s);
    log_jacobian += s;
  }
  return LogScoreDensity(z) + log_jacobian;
}

}  // namespace d2tsc
