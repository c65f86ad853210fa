#include "estimation/model/gp_likelihood.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

// Direct dense evaluation: log N(r; 0, K) = -0.5 r'K^{-1}r - 0.5 log|K|
// - n/2 log 2pi, with K inverted and its determinant taken by LU.
double DenseLogDensity(const std::vector<double>& t, const Eigen::VectorXd& r,
                       const GpKernelOptions& o) {
  const int n = static_cast<int>(t.size());
  Eigen::MatrixXd K(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      K(i, j) =
          o.h0 *
              (o.shape == GpKernelShape::kExponential
                   ? std::exp(-std::abs(t[i] - t[j]) / o.length_scale_s)
                   : std::exp(-std::pow((t[i] - t[j]) / o.length_scale_s, 2))) +
          (i == j ? o.eta * o.eta : 0.0);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  return -0.5 * r.dot(lu.inverse() * r) - 0.5 * std::log(lu.determinant()) -
         0.5 * n * std::log(2 * std::numbers::pi);
}

class GpLikelihoodTest : public ::testing::TestWithParam<int> {};

TEST_P(GpLikelihoodTest, MatchesDenseEvaluation) {
  const int n = GetParam();
  std::mt19937_64 rng(n);
  std::normal_distribution<double> normal(0, 2);
  std::vector<double> t;
  double time = 3.0;
  for (int i = 0; i < n; ++i) {
    t.push_back(time);
    time += i % 7 == 3 ? 10.0 : 5.0;  // an irregular pattern
  }
  for (const GpKernelOptions& o :
       {GpKernelOptions{}, GpKernelOptions{2.0, 0.5, 20.0},
        GpKernelOptions{0.45, 0.25, 13.0, GpKernelShape::kExponential}}) {
    const GpFactor f(t, o);
    std::vector<double> r(f.padded_size(), 0.0);
    Eigen::VectorXd rv(n);
    for (int i = 0; i < n; ++i) rv[i] = r[i] = normal(rng);
    const double want = DenseLogDensity(t, rv, o);
    EXPECT_NEAR(f.LogDensity(r.data()), want, 1e-9 * std::abs(want));
    // Whitening gives the same quadratic form.
    std::vector<double> w(n);
    f.Whiten(r.data(), w.data());
    double q = 0;
    for (double v : w) q += v * v;
    EXPECT_NEAR(f.log_normaliser() - 0.5 * q, want, 1e-9 * std::abs(want));
    // The smoother's leading rows times r, against I - eta^2 K^{-1} formed
    // densely, for every prefix length (the last block written whole).
    Eigen::MatrixXd K(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double z = std::abs(t[i] - t[j]) / o.length_scale_s;
        K(i, j) =
            o.h0 * (o.shape == GpKernelShape::kExponential ? std::exp(-z)
                                                           : std::exp(-z * z)) +
            (i == j ? o.eta * o.eta : 0.0);
      }
    const Eigen::VectorXd smooth = rv - o.eta * o.eta * K.fullPivLu().solve(rv);
    for (int rows = 0; rows <= n; ++rows) {
      std::vector<double> g(f.padded_size(), NAN);
      f.SmoothPrefix(r.data(), rows, g.data());
      for (int i = 0; i < rows; ++i)
        EXPECT_NEAR(g[i], smooth[i], 1e-9 * (1.0 + rv.norm())) << rows << i;
      if (rows == 0) {
        EXPECT_TRUE(std::isnan(g[0]));  // nothing written
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, GpLikelihoodTest,
                         ::testing::Values(1, 7, 24, 30, 36));

TEST(GpFactorCacheTest, SharesFactorsByPatternNotOrigin) {
  GpFactorCache cache{GpKernelOptions{}};
  const GpFactor& a = cache.Get({2.5, 7.5, 12.5});
  const GpFactor& b = cache.Get({102.5, 107.5, 112.5});  // same pattern
  const GpFactor& c = cache.Get({0, 5, 15});
  EXPECT_EQ(&a, &b);
  EXPECT_NE(&a, &c);
  EXPECT_EQ(cache.patterns(), 2);
}

TEST(GpKernelOptionsTest, ValidateNamesTheField) {
  GpKernelOptions o;
  o.eta = 0;
  try {
    o.Validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "eta");
  }
}

}  // namespace
}  // namespace d2tsc
