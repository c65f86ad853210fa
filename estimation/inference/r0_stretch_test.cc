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
  static double MeanR0() {
    return 0.5 * 0.05 * std::sqrt(2 / M_PI) + 0.5 * 4.0;
  }
};

// Four copula chains of 4 000 iterations in the chains' coordinate of `s`
// on the box [0, 1]^2 x [0, 10] veh, from a Laplace approximation at
// (v_n, 0.5, 0) with sds (v_n_sd, 0.1, 1) in theta, mapped back to theta.
std::vector<ChainOutput> ChainsMappedBack(const StretchedDensity& y,
                                          const R0Stretch& s, double v_n,
                                          double v_n_sd, std::uint64_t seed) {
  Box box;
  box.upper = Point3(1.0, 1.0, 10.0);
  LaplaceProposal start;
  start.mean = Point3(v_n, 0.5, 0.0);
  start.covariance =
      Point3(v_n_sd, 0.1, 1.0).array().square().matrix().asDiagonal();
  SamplerOptions o;
  o.iterations = 4000;
  std::vector<std::uint64_t> seeds;
  for (int c = 0; c < 4; ++c) seeds.push_back(StreamSeed({5, seed, 1u * c}));
  return s.ToTheta(
      RunCopulaChains(y, s.ToChains(box), o, s.ToChains(start), seeds));
}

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
  const std::vector<ChainOutput> chains = ChainsMappedBack(y, s, 0.5, 0.1, 7);
  double sum = 0.0, spike = 0.0;
  int n = 0;
  for (const ChainOutput& c : chains)
    for (const Point3& x : c.draws) {
      sum += x[2];
      spike += x[2] < 1.0;
      ++n;
    }
  const double mean = SpikeAndMode::MeanR0();
  // Monte Carlo error of the mean: sd about 2 veh over a few hundred
  // effective draws.
  EXPECT_NEAR(sum / n, mean, 0.25);
  EXPECT_NEAR(spike / n, 0.5, 0.06);
}

TEST(R0StretchTest, ShearMapsByHandAndBack) {
  const R0Stretch s(0.25, 0.5, 0.01);  // y_0 = v_n + 0.01 r_0
  EXPECT_FALSE(s.identity());
  EXPECT_FALSE(R0Stretch(1.0, 0.5, 0.01).identity());
  const Point3 y = s.FromTheta(Point3(0.1, 0.4, 2.0));
  EXPECT_DOUBLE_EQ(y[0], 0.12);
  EXPECT_DOUBLE_EQ(y[1], 0.4);
  EXPECT_DOUBLE_EQ(y[2], 3.5);  // 0.5 / 0.25 below the knee, then 1.5
  const Point3 back = s.ToTheta(y);
  EXPECT_NEAR(back[0], 0.1, 1e-15);
  EXPECT_DOUBLE_EQ(back[2], 2.0);
  Box b;
  b.upper = Point3(0.6, 1.0, 40.0);
  const Box yb = s.ToChains(b);
  EXPECT_DOUBLE_EQ(yb.lower[0], 0.0);
  EXPECT_DOUBLE_EQ(yb.upper[0], 1.0);  // 0.6 + 0.01 x 40
  // The Laplace approximation through the Jacobian at its mean: y_0's
  // variance is var(v_n) + 2 k cov(v_n, r_0) + k^2 var(r_0), and so on.
  LaplaceProposal p;
  p.mean = Point3(0.1, 0.5, 0.2);
  p.covariance << 1, 2, 3, 2, 5, 6, 3, 6, 9;
  const LaplaceProposal q = s.ToChains(p);
  EXPECT_DOUBLE_EQ(q.mean[0], 0.102);
  EXPECT_DOUBLE_EQ(q.mean[2], 0.8);
  EXPECT_NEAR(q.covariance(0, 0), 1 + 2 * 0.01 * 3 + 0.01 * 0.01 * 9, 1e-12);
  EXPECT_NEAR(q.covariance(0, 2), 4 * (3 + 0.01 * 9), 1e-12);
  EXPECT_NEAR(q.covariance(2, 0), q.covariance(0, 2), 1e-12);
  EXPECT_NEAR(q.covariance(0, 1), 2 + 0.01 * 6, 1e-12);
  EXPECT_DOUBLE_EQ(q.covariance(2, 2), 9 * 16);
  EXPECT_DOUBLE_EQ(q.covariance(1, 1), 5);
  EXPECT_THROW(R0Stretch(0.25, 0.5, -0.1), OptionError);
}

// SpikeAndMode's r_0, and v_n on a ridge that trades against it: v_n | r_0
// ~ N(0.6 - 0.05 r_0, 0.02^2), as a cleared cycle's v_n and r_0 trade at
// fixed departures. E[v_n] = 0.6 - 0.05 E[r_0].
class Ridge : public LogDensity {
 public:
  double operator()(const Point3& x) const override {
    const double z = (x[0] - (0.6 - 0.05 * x[2])) / 0.02;
    return SpikeAndMode()(x) - 0.5 * z * z;
  }
};

TEST(R0StretchTest, ShearedDensityIsTheSamePosteriorInsideTheBox) {
  const Ridge theta;
  const R0Stretch s(0.25, 0.25, 0.05);  // y_0 = v_n + 0.05 r_0 = 0.6 + noise
  const StretchedDensity y(theta, s, 0.0, 1.0);
  // Inside the box: theta's density at the mapped point, plus the
  // stretch's log-Jacobian (the shear's is 0). Outside in v_n: 0.
  const Point3 in(0.55, 0.5, 0.5), out_low(0.01, 0.5, 5.0),
      out_high(1.2, 0.5, 0.0);
  EXPECT_DOUBLE_EQ(
      y(in), theta(Point3(0.55 - 0.05 * 0.125, 0.5, 0.125)) + std::log(0.25));
  EXPECT_EQ(y(out_low), -INFINITY);   // v_n = 0.01 - 0.05 x 4.25 < 0
  EXPECT_EQ(y(out_high), -INFINITY);  // v_n = 1.2 > 1
  const std::vector<double> y0 = {in[0], out_low[0], out_high[0], 0.3},
                            y1 = {0.5, 0.5, 0.5, 0.5},
                            y2 = {in[2], out_low[2], out_high[2], 2.0};
  std::vector<double> batch(4);
  y.EvaluateBatch(y0.data(), y1.data(), y2.data(), 4, batch.data());
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(batch[i], y(Point3(y0[i], y1[i], y2[i]))) << i;
  // Copula chains in the sheared coordinate, mapped back, draw theta's
  // distribution.
  const std::vector<ChainOutput> chains = ChainsMappedBack(y, s, 0.6, 0.02, 9);
  double r0 = 0.0, v_n = 0.0, spike = 0.0;
  int n = 0;
  for (const ChainOutput& c : chains)
    for (const Point3& x : c.draws) {
      EXPECT_GE(x[0], 0.0);
      r0 += x[2];
      v_n += x[0];
      spike += x[2] < 1.0;
      ++n;
    }
  const double mean_r0 = SpikeAndMode::MeanR0();
  EXPECT_NEAR(r0 / n, mean_r0, 0.25);
  EXPECT_NEAR(spike / n, 0.5, 0.06);
  // v_n's mean follows r_0's along the ridge (its Monte Carlo error is
  // 0.05 x r_0's).
  EXPECT_NEAR(v_n / n, 0.6 - 0.05 * mean_r0, 0.015);
}

}  // namespace
}  // namespace d2tsc
