#include "estimation/inference/newell_density_batch.h"

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "estimation/inference/newell_fit.h"
#include "estimation/inference/test_newell_lane.h"
#include "estimation/model/gp_kernels.h"

namespace d2tsc {
namespace {

// The carried states a lane-cycle's priors take: none, a queue that
// cleared, a residual carried from a jam, and the backward pass's smoothed
// priors.
std::vector<CarriedState> Carried() {
  std::vector<CarriedState> out(4);
  out[1].valid = true;
  out[1].zero_share = 0.9;
  out[1].residual_mean_veh = 1.5;
  out[1].residual_sd_veh = 1.0;
  out[1].departures_veh = 17.0;
  out[1].demand_veh_s = 0.1;
  out[2] = out[1];
  out[2].zero_share = 0.05;
  out[2].residual_mean_veh = 30.0;
  out[2].residual_sd_veh = 6.0;
  out[2].departures_veh = 18.0;
  out[2].demand_veh_s = 0.2;
  out[3] = out[2];
  out[3].smoothed = true;
  out[3].smoothed_r0_veh = 25.0;
  out[3].smoothed_r0_sd_veh = 4.0;
  out[3].smoothed_v_n = 0.18;
  return out;
}

// Thetas over the box, with its edges (v_n = 0, r_0 = 0) among them; 37 of
// them, so that every vector width ends on a partial vector.
void Thetas(const Box& box, std::vector<double>* v, std::vector<double>* s,
            std::vector<double>* r) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit;
  for (int i = 0; i < 37; ++i) {
    double x[3];
    for (int d = 0; d < 3; ++d)
      x[d] = box.lower[d] + unit(rng) * (box.upper[d] - box.lower[d]);
    if (i % 9 == 0) x[0] = 0.0;
    if (i % 7 == 0) x[2] = 0.0;
    if (i % 11 == 0) x[2] = 0.3 * unit(rng);  // the spike's scale
    v->push_back(x[0]);
    s->push_back(x[1]);
    r->push_back(x[2]);
  }
}

TEST(NewellDensityBatchTest, MatchesTheScalarDensityOnEveryTarget) {
  const testing::NewellLaneDay day;
  const NewellOptions priors;
  const Box box = NewellBox(day.lane, ParameterBounds{}, priors);
  std::vector<double> v, s, r;
  Thetas(box, &v, &s, &r);
  const int count = static_cast<int>(v.size());
  int compared = 0;
  for (int k : {0, 5, 20, 21, 39}) {
    for (const CarriedState& carried : Carried()) {
      const NewellCycleDensity target(day.cycles[k], day.lane, *day.factor,
                                      priors, box, carried);
      std::vector<double> want(count);
      for (int i = 0; i < count; ++i)
        want[i] = target(Point3(v[i], s[i], r[i]));
      std::map<std::int64_t, std::vector<double>> by_target;
      for (std::int64_t t : gp_kernels::RunnableTargets()) {
        hwy::SetSupportedTargetsForTest(t);
        std::vector<double> got(count, NAN);
        target.EvaluateBatch(v.data(), s.data(), r.data(), count, got.data());
        for (int i = 0; i < count; ++i) {
          ASSERT_TRUE(std::isfinite(want[i])) << i;
          // The batch computes in single precision (2^-24 = 6e-8 of each
          // term, a few hundred terms; 4.7e-7 of the scale measured here):
          // 2e-6 of the scale bounds it with room.
          EXPECT_NEAR(got[i], want[i], 2e-6 * std::max(1.0, std::abs(want[i])))
              << gp_kernels::TargetName(t) << " cycle " << k << " theta " << i
              << " (" << v[i] << ", " << s[i] << ", " << r[i] << ")";
          ++compared;
        }
        by_target[t] = got;
      }
      hwy::SetSupportedTargetsForTest(0);
      // Every lane does the same fused arithmetic: AVX2 and AVX-512 agree
      // bit for bit, so the chains do not depend on the machine.
      if (!by_target.count(HWY_AVX2)) continue;
      for (std::int64_t wide : {HWY_AVX3, HWY_AVX3_DL}) {
        if (!by_target.count(wide)) continue;
        for (int i = 0; i < count; ++i)
          EXPECT_EQ(by_target[HWY_AVX2][i], by_target[wide][i])
              << gp_kernels::TargetName(wide) << " theta " << i;
      }
    }
  }
  EXPECT_GT(compared, 0);
}

TEST(NewellDensityBatchTest, AMisfitLowersTheDensityAsTheScalarOneDoes) {
  // A count moved by 5 vehicles changes the batch density by what it
  // changes the scalar one: the batch reads the counts it is given.
  testing::NewellLaneDay day;
  const NewellOptions priors;
  const Box box = NewellBox(day.lane, ParameterBounds{}, priors);
  const CarriedState carried;
  const double v = 0.1, s = 0.45, r = 0.0;
  const NewellCycleDensity before(day.cycles[3], day.lane, *day.factor, priors,
                                  box, carried);
  day.cycles[3].count_veh[4] += 5.0;
  const NewellCycleDensity after(day.cycles[3], day.lane, *day.factor, priors,
                                 box, carried);
  double a = NAN, b = NAN;
  before.EvaluateBatch(&v, &s, &r, 1, &a);
  after.EvaluateBatch(&v, &s, &r, 1, &b);
  EXPECT_LT(b, a - 1.0);
  // To the batch's single precision (2e-6 of the densities' scale).
  const double want = before(Point3(v, s, r)) - after(Point3(v, s, r));
  EXPECT_NEAR(a - b, want, 2e-6 * std::max(std::abs(a), std::abs(b)));
}

}  // namespace
}  // namespace d2tsc
