#include "estimation/inference/sample_covariance.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace d2tsc {
namespace {

TEST(SampleCovarianceTest, TwoPointsByHand) {
  const std::vector<Eigen::Vector3d> x = {{1.0, 2.0, 3.0}, {3.0, 0.0, 3.0}};
  Eigen::Vector3d mean;
  Eigen::Matrix3d cov;
  SampleCovariance(x.data(), 2, &mean, &cov);
  EXPECT_EQ(mean, Eigen::Vector3d(2.0, 1.0, 3.0));
  // Deviations (-1, 1, 0) and (1, -1, 0), divisor n - 1 = 1.
  Eigen::Matrix3d want;
  want << 2, -2, 0, -2, 2, 0, 0, 0, 0;
  EXPECT_EQ(cov, want);
}

// Every count modulo the four partial sums, against the textbook sums,
// on points far from the origin (a pool of v_s near 0.45 or r_0 near a
// storage of hundreds of vehicles).
TEST(SampleCovarianceTest, MatchesTheTwoPassSumsAtEveryRemainder) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  for (int n : {3, 4, 5, 6, 7, 1001}) {
    std::vector<Eigen::Vector3d> x(n);
    for (auto& p : x)
      p = Eigen::Vector3d(0.1 + 0.01 * normal(rng), 0.45 + normal(rng),
                          300.0 + 5.0 * normal(rng));
    for (auto& p : x) p[1] += 0.5 * p[0];  // correlated
    Eigen::Vector3d want_mean = Eigen::Vector3d::Zero();
    for (const auto& p : x) want_mean += p;
    want_mean /= n;
    Eigen::Matrix3d want = Eigen::Matrix3d::Zero();
    for (const auto& p : x)
      want += (p - want_mean) * (p - want_mean).transpose();
    want /= n - 1;
    Eigen::Vector3d mean;
    Eigen::Matrix3d cov;
    SampleCovariance(x.data(), n, &mean, &cov);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(mean[a], want_mean[a], 1e-13 * std::abs(want_mean[a])) << n;
      for (int b = 0; b < 3; ++b) {
        const double scale = std::sqrt(want(a, a) * want(b, b));
        EXPECT_NEAR(cov(a, b), want(a, b), 1e-12 * scale) << n;
        EXPECT_EQ(cov(a, b), cov(b, a));
      }
    }
  }
}

}  // namespace
}  // namespace d2tsc
