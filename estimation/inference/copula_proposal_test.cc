#include "estimation/inference/copula_proposal.h"

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "estimation/model/gp_kernels.h"

namespace d2tsc {
namespace {

// A posterior shaped like a quiet lane-cycle's (the shape that defeated the
// Laplace proposal): a log-normal arrival rate near its bound 0, a normal
// saturation flow and a half-normal residual queue at its bound 0.
struct QuietTarget {
  Point3 Draw(std::mt19937_64& rng) const {
    std::normal_distribution<double> n;
    const double a = n(rng), b = n(rng), c = n(rng);
    return Point3(std::exp(-5.0 + 0.8 * a), 0.45 + 0.15 * b, 0.5 * std::abs(c));
  }
  // Normalised.
  double LogDensity(const Point3& x) const {
    if (x[0] <= 0 || x[2] < 0) return -INFINITY;
    const double a = (std::log(x[0]) + 5.0) / 0.8;
    const double b = (x[1] - 0.45) / 0.15;
    const double c = x[2] / 0.5;
    return -0.5 * (a * a + b * b + c * c) - std::log(x[0] * 0.8) -
           std::log(0.15) - std::log(0.5) - 1.5 * std::log(2 * M_PI) +
           std::log(2.0);
  }
};

Box QuietBox() {
  Box b;
  b.lower = Point3(0, -1.0, 0);
  b.upper = Point3(0.6, 2.0, 30.0);
  return b;
}

std::vector<Point3> Pilot(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Point3> p;
  for (int i = 0; i < n; ++i) p.push_back(QuietTarget().Draw(rng));
  return p;
}

TEST(CopulaProposalTest, DrawsMatchTheirOwnDensity) {
  const auto q = CopulaProposal::Fit(Pilot(800, 3), QuietBox(), {});
  ASSERT_TRUE(q.has_value());
  // E_q[p / q] = 1 for a normalised p only if LogDensity is the density of
  // Draw (normalised, Jacobians right, both components counted).
  std::mt19937_64 rng(4);
  double sum = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const Point3 x = q->Draw(rng);
    sum += std::exp(QuietTarget().LogDensity(x) - q->LogDensity(x));
  }
  EXPECT_NEAR(sum / n, 1.0, 0.03);
}

TEST(CopulaProposalTest, IndependenceSamplerAcceptsMostProposals) {
  // A pilot of the size the sampler pools (800 draws): the Laplace proposal
  // at the mode is accepted about a third of the time on such shapes.
  const auto q = CopulaProposal::Fit(Pilot(800, 5), QuietBox(), {});
  ASSERT_TRUE(q.has_value());
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u;
  Point3 x = Pilot(1, 7)[0];
  double lw = QuietTarget().LogDensity(x) - q->LogDensity(x);
  int accepted = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Point3 y = q->Draw(rng);
    const double wy = QuietTarget().LogDensity(y) - q->LogDensity(y);
    if (std::log(u(rng)) < wy - lw) {
      x = y;
      lw = wy;
      ++accepted;
    }
  }
  EXPECT_GT(accepted, 0.65 * n);
}

// A tight box with a pilot's mass against both bounds of it.
Box TightBox() {
  Box box;
  box.lower = Point3(0, 0.1, 0);
  box.upper = Point3(0.6, 1.0, 10);
  return box;
}
std::vector<Point3> TightBoxPilot(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  std::vector<Point3> pilot;
  for (int i = 0; i < 400; ++i)
    pilot.emplace_back(std::abs(n(rng)) * 0.01, 1.0 - std::abs(n(rng)) * 0.02,
                       0.5 + 0.1 * n(rng));
  return pilot;
}

// The density a draw comes with (from its scores) is the density of the
// point drawn (LogDensity inverts the maps): in the knots and in the tails
// against both bounds, of both mixture components.
TEST(CopulaProposalTest, DrawsCarryTheirOwnDensity) {
  std::mt19937_64 rng(9);
  const Box box = TightBox();
  const std::vector<Point3> pilot = TightBoxPilot(rng);
  const auto q = CopulaProposal::Fit(pilot, box, {});
  ASSERT_TRUE(q.has_value());
  int tails = 0;
  for (int i = 0; i < 20000; ++i) {
    double lq = 0.0;
    const Point3 x = q->Draw(rng, &lq);
    // Near a bound x itself is rounded: log(bound - x) has a relative error
    // of about eps * width / gap.
    double rounding = 0.0;
    for (int d = 0; d < 3; ++d)
      rounding += 1e-15 * (box.upper[d] - box.lower[d]) /
                  std::min(x[d] - box.lower[d], box.upper[d] - x[d]);
    ASSERT_NEAR(lq, q->LogDensity(x),
                1e-9 * std::max(1.0, std::abs(lq)) + 4 * rounding)
        << x.transpose();
    tails += x[0] < pilot[0][0] * 1e-3 || x[1] > 1.0 - 1e-4;
  }
  EXPECT_GT(tails, 0);
}

TEST(CopulaProposalTest, DrawsStayInsideTheBox) {
  // Mass against both bounds of a tight box.
  std::mt19937_64 rng(8);
  const Box box = TightBox();
  const std::vector<Point3> pilot = TightBoxPilot(rng);
  const auto q = CopulaProposal::Fit(pilot, box, {});
  ASSERT_TRUE(q.has_value());
  for (int i = 0; i < 20000; ++i) {
    const Point3 x = q->Draw(rng);
    for (int d = 0; d < 3; ++d) {
      ASSERT_GT(x[d], box.lower[d]);
      ASSERT_LT(x[d], box.upper[d]);
    }
    ASSERT_TRUE(std::isfinite(q->LogDensity(x)));
  }
  EXPECT_EQ(q->LogDensity(Point3(0.0, 0.5, 1.0)), -INFINITY);  // on a bound
  EXPECT_EQ(q->LogDensity(Point3(0.1, 1.5, 1.0)), -INFINITY);  // outside
}

TEST(CopulaProposalTest, ScoreInvertsValueWithItsSlope) {
  const auto q = CopulaProposal::Fit(Pilot(800, 9), QuietBox(), {});
  ASSERT_TRUE(q.has_value());
  for (int d = 0; d < 3; ++d)
    for (double z = -5.0; z <= 5.0; z += 0.37) {
      const double x = q->Value(d, z);
      double log_slope = 0.0;
      EXPECT_NEAR(q->Score(d, x, &log_slope), z, 1e-9) << d << " " << z;
      const double h = 1e-6;
      const double numeric =
          2 * h / (q->Value(d, z + h) - q->Value(d, z - h));  // dz/dx
      EXPECT_NEAR(log_slope, std::log(numeric), 1e-4) << d << " " << z;
    }
}

TEST(CopulaProposalTest, RepresentsABimodalMarginal) {
  // A residual queue that either cleared (near 0) or did not (about 8
  // vehicles), 30% / 70%: the marginal map keeps both modes.
  std::mt19937_64 rng(10);
  std::normal_distribution<double> n;
  std::uniform_real_distribution<double> u;
  std::vector<Point3> pilot;
  for (int i = 0; i < 2000; ++i)
    pilot.emplace_back(
        0.1 + 0.01 * n(rng), 0.45 + 0.05 * n(rng),
        u(rng) < 0.3 ? std::abs(0.3 * n(rng)) : 8.0 + 1.0 * n(rng));
  const auto q = CopulaProposal::Fit(pilot, QuietBox(), {});
  ASSERT_TRUE(q.has_value());
  int low = 0, middle = 0;
  const int draws = 20000;
  for (int i = 0; i < draws; ++i) {
    const double r0 = q->Draw(rng)[2];
    low += r0 < 2.0;
    middle += r0 > 2.5 && r0 < 5.0;
  }
  // The widening moves some mass from the modes to the tails and the gap.
  EXPECT_NEAR(low / double(draws), 0.3, 0.08);
  // The gap between the modes: a Gaussian with the draws' mean and sd puts
  // 24% there, the target 0.1%; nine knots leave about 6%.
  EXPECT_LT(middle / double(draws), 0.08);
}

TEST(CopulaProposalTest, BatchDrawsAreTheScalarDrawsOnEveryTarget) {
  const auto q = CopulaProposal::Fit(Pilot(800, 3), QuietBox(), {});
  ASSERT_TRUE(q.has_value());
  // Normals up to 4 sd, so that both tails of every marginal are hit, and
  // both components; 61 of them, so that every width ends on a partial
  // vector.
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> unit;
  std::normal_distribution<double> normal;
  const int n = 61;
  std::vector<double> pick(n), a(n), b(n), c(n);
  for (int i = 0; i < n; ++i) {
    pick[i] = unit(rng);
    a[i] = 2.0 * normal(rng);
    b[i] = 2.0 * normal(rng);
    c[i] = 2.0 * normal(rng);
  }
  int tails = 0;
  std::map<std::int64_t, std::vector<double>> by_target;
  for (std::int64_t t : gp_kernels::RunnableTargets()) {
    hwy::SetSupportedTargetsForTest(t);
    std::vector<double> x0(n), x1(n), x2(n), lq(n);
    q->DrawBatch(pick.data(), a.data(), b.data(), c.data(), n, x0.data(),
                 x1.data(), x2.data(), lq.data());
    for (int i = 0; i < n; ++i) {
      double want_lq = 0.0;
      const Point3 want =
          q->DrawFrom(pick[i], Eigen::Vector3d(a[i], b[i], c[i]), &want_lq);
      const Point3 got(x0[i], x1[i], x2[i]);
      for (int d = 0; d < 3; ++d)
        EXPECT_NEAR(got[d], want[d], 1e-12 * (std::abs(want[d]) + 1e-3))
            << gp_kernels::TargetName(t) << " draw " << i << " dim " << d;
      EXPECT_NEAR(lq[i], want_lq, 1e-11 * std::max(1.0, std::abs(want_lq)))
          << gp_kernels::TargetName(t) << " draw " << i;
      tails += std::abs(a[i]) > 2.5 || std::abs(c[i]) > 2.5;
    }
    std::vector<double> all = x0;
    all.insert(all.end(), x1.begin(), x1.end());
    all.insert(all.end(), x2.begin(), x2.end());
    all.insert(all.end(), lq.begin(), lq.end());
    by_target[t] = all;
  }
  hwy::SetSupportedTargetsForTest(0);
  EXPECT_GT(tails, 0);
  if (!by_target.count(HWY_AVX2)) return;
  for (std::int64_t wide : {HWY_AVX3, HWY_AVX3_DL}) {
    if (!by_target.count(wide)) continue;
    for (size_t i = 0; i < by_target[wide].size(); ++i)
      EXPECT_EQ(by_target[HWY_AVX2][i], by_target[wide][i])
          << gp_kernels::TargetName(wide) << " " << i;
  }
}

TEST(CopulaProposalTest, StuckPilotGivesNoProposal) {
  const std::vector<Point3> stuck(100, Point3(0.1, 0.4, 2.0));
  EXPECT_FALSE(CopulaProposal::Fit(stuck, QuietBox(), {}).has_value());
  EXPECT_FALSE(CopulaProposal::Fit(Pilot(10, 1), QuietBox(), {}).has_value());
}

TEST(CopulaProposalOptionsTest, NameTheBadField) {
  CopulaProposalOptions o;
  o.knots = 2;
  try {
    o.Validate();
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("knots"), std::string::npos);
  }
  o = {};
  o.wide_share = 1.0;
  EXPECT_THROW(o.Validate(), std::exception);
}

}  // namespace
}  // namespace d2tsc
