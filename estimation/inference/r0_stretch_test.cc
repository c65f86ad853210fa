#include "estimation/inference/r0_stretch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "estimation/inference/copula_sampler.h"
#include "estimation/inference/seed_sequence.h"
#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

TEST(R0StretchTest, MapsByHandAndBack) {
  const R0Stretch s(0.25, 0.5);  // [0, 0.5) veh is [0, 2) in y
  EXPECT_DOUBLE_EQ(s.ToR0(1.0), 0.25);
  EXPECT_DOUBLE_EQ(s.ToR0(2.0), 0.5);  // the knee, from both sides
  EXPECT_NEAR(s.ToR0(2.0 - 1e-12), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(s.ToR0(5.0), 3.5);
  for (double r : {0.0, 0.01, 0.3, 0.5, 0.7, 4.0, 40.0})
    EXPECT_NEAR(s.ToR0(s.FromR0(r)), r, 1e-12) << r;
  // The log-Jacobian is the slope's on either side of the knee.
  for (double y : {0.3, 1.9, 2.1, 7.0}) {
    const double h = 1e-6;
    EXPECT_NEAR(s.LogJacobian(y),
                std::log((s.ToR0(y + h) - s.ToR0(y - h)) / (2 * h)), 1e-6)
        << y;
  }
  EXPECT_TRUE(R0Stretch(1.0, 0.5).identity());
  EXPECT_DOUBLE_EQ(R0Stretch(1.0, 0.5).ToR0(0.3), 0.3);
}

TEST(R0StretchTest, BoxAndLaplaceInTheChainsCoordinate) {
  const R0Stretch s(0.25, 0.5);
  Box b;
  b.upper = Point3(0.6, 1.0, 40.0);
  const Box y = s.ToChains(b);
  EXPECT_DOUBLE_EQ(y.lower[2], 0.0);
  EXPECT_DOUBLE_EQ(y.upper[2], 41.5);
  EXPECT_DOUBLE_EQ(y.upper[0], 0.6);
  LaplaceProposal p;
  p.mean = Point3(0.1, 0.5, 0.2);  // below the knee: r_0's sd x 4
  p.covariance << 1, 2, 3, 2, 5, 6, 3, 6, 9;
  const LaplaceProposal q = s.ToChains(p);
  EXPECT_DOUBLE_EQ(q.mean[2], 0.8);
  EXPECT_DOUBLE_EQ(q.covariance(2, 2), 9 * 16);
  EXPECT_DOUBLE_EQ(q.covariance(0, 2), 3 * 4);
  EXPECT_DOUBLE_EQ(q.covariance(2, 1), 6 * 4);
  EXPECT_DOUBLE_EQ(q.covariance(0, 1), 2);
}

TEST(R0StretchTest, RejectsSlopesOutsideTheUnitIntervalAndKneesAtZero) {
  EXPECT_THROW(R0Stretch(0.0, 0.5), OptionError);
  EXPECT_THROW(R0Stretch(1.5, 0.5), OptionError);
  EXPECT_THROW(R0Stretch(0.5, 0.0), OptionError);
}

// On the unit box in (v_n, v_s) and [0, 10] veh in r_0: half the mass in
// a half-normal spike of scale 0.05 at 0, half in a normal at 4 veh (sd
// 1), the first two coordinates uniform. E[r_0] = 0.5 (0.05 sqrt(2 / pi))
// + 0.5 x 4 (the normal's truncation at 0 and 10 is negligible).
class SpikeAndMode : public LogDensity {
 public:
  double operator()(const Point3& x) const override {
    const double r = x[2];
    const double spike =
        std::exp(-0.5 * (r / 0.05) * (r / 0.05)) / (0.05 * std::sqrt(M_PI / 2));
    const double mode =
        std::exp(-0.5 * (r - 4) * (r - 4)) / std::sqrt(2 * M_PI);
    return std::log(0.5 * spike + 0.5 * mode);
  }
};

TEST(R0StretchTest, StretchedDensityIsTheSamePosterior) {
  const SpikeAndMode theta;
  const R0Stretch s(0.25, 0.25);
  const StretchedDensity y(theta, s);
  // Its batch is its pointwise value.
  const std::vector<double> y0 = {0.1, 0.2, 0.3, 0.4},
                            y1 = {0.5, 0.5, 0.5, 0.5},
                            y2 = {0.0, 0.5, 0.99, 5.0};
  std::vector<double> out(4);
  y.EvaluateBatch(y0.data(), y1.data(), y2.data(), 4, out.data());
  for (int i = 0; i < 4; ++i)
    EXPECT_DOUBLE_EQ(out[i], y(Point3(y0[i], y1[i], y2[i]))) << i;
  EXPECT_DOUBLE_EQ(y(Point3(0.1, 0.5, 0.5)),
                   theta(Point3(0.1, 0.5, 0.125)) + std::log(0.25));
  // Copula chains in y, mapped back, draw theta's distribution.
  Box box;
  box.upper = Point3(1.0, 1.0, 10.0);
  LaplaceProposal start;
  start.mean = Point3(0.5, 0.5, 0.0);
  start.covariance =
      Point3(0.1, 0.1, 1.0).array().square().matrix().asDiagonal();
  SamplerOptions o;
  o.iterations = 4000;
  std::vector<std::uint64_t> seeds;
  for (int c = 0; c < 4; ++c) seeds.push_back(StreamSeed({5, 7, 1u * c}));
  const std::vector<ChainOutput> chains = s.ToTheta(
      RunCopulaChains(y, s.ToChains(box), o, s.ToChains(start), seeds));
  double sum = 0.0, spike = 0.0;
  int n = 0;
  for (const ChainOutput& c : chains)
    for (const Point3& x : c.draws) {
      sum += x[2];
      spike += x[2] < 1.0;
      ++n;
    }
  const double mean = 0.5 * 0.05 * std::sqrt(2 / M_PI) + 0.5 * 4.0;
  // Monte Carlo error of the mean: sd about 2 veh over a few hundred
  // effective draws.
  EXPECT_NEAR(sum / n, mean, 0.25);
  EXPECT_NEAR(spike / n, 0.5, 0.06);
}

}  // namespace
}  // namespace d2tsc
