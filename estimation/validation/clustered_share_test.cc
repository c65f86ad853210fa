#include "estimation/validation/clustered_share.h"

#include <gtest/gtest.h>

#include <cmath>

namespace d2tsc {
namespace {

// Four lanes of 100 cycles: two lanes covered every truth, two none. The
// share is 1/2 of 400 rows, but the data hold four independent outcomes:
// residuals +-50 per cluster, se^2 = 4/3 x 4 x 2500 / 400^2 = 1/12.
TEST(ClusteredShareTest, WholeClustersCountAsOneOutcomeEach) {
  ClusteredShare s;
  for (int lane = 0; lane < 4; ++lane)
    for (int i = 0; i < 100; ++i) s.Add(lane, lane < 2);
  EXPECT_EQ(s.rows(), 400);
  EXPECT_EQ(s.clusters(), 4);
  EXPECT_DOUBLE_EQ(s.share(), 0.5);
  EXPECT_NEAR(s.standard_error(), std::sqrt(1.0 / 12.0), 1e-15);
}

// Every row its own cluster: the binomial sqrt(p (1 - p) / (N - 1)).
TEST(ClusteredShareTest, SingletonClustersGiveTheBinomialError) {
  ClusteredShare s;
  for (int i = 0; i < 200; ++i) s.Add(i, i % 10 != 0);  // 180 hits
  EXPECT_DOUBLE_EQ(s.share(), 0.9);
  EXPECT_NEAR(s.standard_error(), std::sqrt(0.9 * 0.1 / 199.0), 1e-15);
}

// Clusters of unequal size, by hand: (3 of 4) and (0 of 2): p = 1/2,
// residuals 3 - 2 = 1 and 0 - 1 = -1, se^2 = 2 x 2 / 36.
TEST(ClusteredShareTest, UnequalClustersByHand) {
  ClusteredShare s;
  for (bool hit : {true, true, true, false}) s.Add(7, hit);
  for (bool hit : {false, false}) s.Add(-3, hit);
  EXPECT_DOUBLE_EQ(s.share(), 0.5);
  EXPECT_NEAR(s.standard_error(), std::sqrt(4.0 / 36.0), 1e-15);
}

TEST(ClusteredShareTest, OneClusterHasNoError) {
  ClusteredShare s;
  EXPECT_TRUE(std::isnan(s.share()));
  for (int i = 0; i < 10; ++i) s.Add(1, i < 9);
  EXPECT_DOUBLE_EQ(s.share(), 0.9);
  EXPECT_TRUE(std::isnan(s.standard_error()));
}

}  // namespace
}  // namespace d2tsc
