#include "rl/plan_distribution.h"

#include <gtest/gtest.h>

#include <cmath>

namespace d2tsc::rl {
namespace {

double Sigmoid(double z) { return 1 / (1 + std::exp(-z)); }

// E[sigmoid(z)], z ~ N(mu, sd), by the trapezoid rule on +-10 sd.
double LogitNormalMean(double mu, double sd) {
  const int n = 200000;
  double sum = 0, h = 20.0 * sd / n;
  for (int i = 0; i <= n; ++i) {
    const double z = mu - 10 * sd + i * h;
    const double w = (i == 0 || i == n) ? 0.5 : 1.0;
    sum += w * Sigmoid(z) * std::exp(-0.5 * std::pow((z - mu) / sd, 2)) /
           (sd * std::sqrt(2 * M_PI));
  }
  return sum * h;
}

// argmax over a grid of x in (0, 1) of the logit-normal density
// N(logit x; mu, sd) / (x (1 - x)).
double LogitNormalMode(double mu, double sd) {
  double best = -1e300, arg = 0;
  for (int i = 1; i < 1000000; ++i) {
    const double x = i / 1e6, z = std::log(x / (1 - x));
    const double f =
        -0.5 * std::pow((z - mu) / sd, 2) - std::log(x) - std::log1p(-x);
    if (f > best) best = f, arg = x;
  }
  return arg;
}

// With two phases z = (logit c, logit y_1), and both are logit-normal.
torch::Tensor Plan(double mu0, double sd0, double mu1, double sd1,
                   PlanSummary how) {
  const torch::Tensor mu = torch::tensor({{mu0, mu1}}, torch::kFloat32);
  const torch::Tensor log_std =
      torch::tensor({{std::log(sd0), std::log(sd1)}}, torch::kFloat32);
  return SummarisePlan(mu, log_std, how);
}

TEST(PlanDistributionTest, MedianIsTheMeanInZMappedToAPlan) {
  const torch::Tensor a = Plan(1.0, 2.0, -0.5, 0.3, PlanSummary::kMedian);
  EXPECT_NEAR(a[0][0].item<double>(), Sigmoid(1.0), 1e-6);
  EXPECT_NEAR(a[0][1].item<double>(), Sigmoid(-0.5), 1e-6);
  EXPECT_NEAR(a[0][2].item<double>(), 1 - Sigmoid(-0.5), 1e-6);
}

TEST(PlanDistributionTest, MeanIsTheLogitNormalMean) {
  const torch::Tensor a = Plan(1.5, 1.2, -0.5, 0.3, PlanSummary::kMean);
  // 2048 antithetic points: Monte Carlo error of about sd(c)/45.
  EXPECT_NEAR(a[0][0].item<double>(), LogitNormalMean(1.5, 1.2), 4e-3);
  EXPECT_NEAR(a[0][1].item<double>(), LogitNormalMean(-0.5, 0.3), 2e-3);
  EXPECT_NEAR(a[0][1].item<double>() + a[0][2].item<double>(), 1.0, 1e-6);
  // Mass near the upper bound pulls the mean below the median.
  EXPECT_LT(a[0][0].item<double>(), Sigmoid(1.5) - 0.03);
  // Symmetric about 0.5: exact with antithetic points.
  EXPECT_NEAR(Plan(0.0, 2.0, 0.0, 1.0, PlanSummary::kMean)[0][0].item<double>(),
              0.5, 1e-6);
}

TEST(PlanDistributionTest, ModeIsTheDensityMaximumOnPlans) {
  for (double mu : {-1.0, 0.4, 1.5})
    for (double sd : {0.3, 0.8, 1.3}) {
      const torch::Tensor a = Plan(mu, sd, 0.2, 0.5, PlanSummary::kMode);
      EXPECT_NEAR(a[0][0].item<double>(), LogitNormalMode(mu, sd), 2e-4)
          << mu << " " << sd;
      EXPECT_NEAR(a[0][1].item<double>(), LogitNormalMode(0.2, 0.5), 2e-4);
    }
  // sd > sqrt 2: two modes, near the bounds; with the median above 0.5 the
  // higher one is near 1 (z about mu + sd^2), and the iteration finds it.
  const double c =
      Plan(1.0, 2.5, 0.0, 0.5, PlanSummary::kMode)[0][0].item<double>();
  EXPECT_NEAR(c, LogitNormalMode(1.0, 2.5), 2e-4);
  EXPECT_GT(c, 0.999);
}

}  // namespace
}  // namespace d2tsc::rl
