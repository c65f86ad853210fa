#include "estimation/inference/newell_quantities_batch.h"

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

// Draws over the lane's plausible range (queues that clear and that do
// not, residuals at 0 and past the range), 45 of them, so that every
// vector width ends on a partial vector.
std::vector<Point3> Draws() {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> v_n(0.0, 0.4), v_s(0.3, 0.6),
      r0(0.0, 40.0);
  std::vector<Point3> x;
  for (int i = 0; i < 45; ++i)
    x.emplace_back(v_n(rng), v_s(rng), i % 5 == 0 ? 0.0 : r0(rng));
  return x;
}

TEST(NewellQuantitiesBatchTest, MatchesTheScalarQuantitiesOnEveryTarget) {
  const testing::NewellLaneDay day;
  const NewellLane nl = NewellLaneOf(day.lane, 3.0);
  const std::vector<Point3> x = Draws();
  const int n = static_cast<int>(x.size());
  int over = 0, cleared = 0, corrected = 0;
  for (int k : {0, 8, 20, 21, 33}) {
    const LaneCycle& c = day.cycles[k];
    // Without counts (no correction), with them, and with the previous
    // green's departures known or not.
    for (int variant = 0; variant < 3; ++variant) {
      const NewellCycle geometry{c.red_s, c.green_s, c.prev_green_s,
                                 variant == 2 ? 15.0 : NAN};
      const NewellQuantities f(nl, geometry, variant == 0 ? nullptr : &c,
                               day.factor.get());
      std::map<std::int64_t, std::vector<DrawQuantities>> by_target;
      for (std::int64_t t : gp_kernels::RunnableTargets()) {
        hwy::SetSupportedTargetsForTest(t);
        std::vector<DrawQuantities> got(n);
        f.Batch(x.data(), n, got.data());
        for (int i = 0; i < n; ++i) {
          const DrawQuantities want = f(x[i]);
          auto near = [&](double a, double b, const char* what) {
            // Single precision in the batch: 1.1e-6 of the scale measured
            // here, 4e-6 allowed.
            EXPECT_NEAR(a, b, 4e-6 * std::max(1.0, std::abs(b)))
                << what << " " << gp_kernels::TargetName(t) << " cycle " << k
                << " variant " << variant << " draw " << i;
          };
          near(got[i].max_queue_m, want.max_queue_m, "queue");
          near(got[i].delay_veh_s, want.delay_veh_s, "delay");
          near(got[i].end_residual_veh, want.end_residual_veh, "residual");
          near(got[i].departures_veh, want.departures_veh, "departures");
          EXPECT_EQ(got[i].oversaturated, want.oversaturated) << i;
          over += want.oversaturated;
          cleared += !want.oversaturated;
          if (variant > 0) {
            const DrawQuantities plain =
                NewellQuantities(nl, geometry, nullptr, nullptr)(x[i]);
            corrected += plain.delay_veh_s != want.delay_veh_s;
          }
        }
        by_target[t] = got;
      }
      hwy::SetSupportedTargetsForTest(0);
      if (!by_target.count(HWY_AVX2)) continue;
      for (std::int64_t wide : {HWY_AVX3, HWY_AVX3_DL}) {
        if (!by_target.count(wide)) continue;
        for (int i = 0; i < n; ++i) {
          const DrawQuantities& a = by_target[HWY_AVX2][i];
          const DrawQuantities& b = by_target[wide][i];
          EXPECT_EQ(a.max_queue_m, b.max_queue_m) << i;
          EXPECT_EQ(a.delay_veh_s, b.delay_veh_s) << i;
          EXPECT_EQ(a.end_residual_veh, b.end_residual_veh) << i;
        }
      }
    }
  }
  // The cases cover both regimes and the correction.
  EXPECT_GT(over, 0);
  EXPECT_GT(cleared, 0);
  EXPECT_GT(corrected, 0);
}

}  // namespace
}  // namespace d2tsc
