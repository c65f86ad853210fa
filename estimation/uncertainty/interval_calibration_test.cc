#include "estimation/uncertainty/interval_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "estimation/io/input_error.h"
#include "estimation/io/test_files.h"
#include "estimation/uncertainty/predictive_intervals.h"

namespace d2tsc {
namespace {

// Rows whose truth is point + e, e ~ N(0, sd^2 + floor^2 + (slope point)^2).
std::vector<CalibrationRow> GaussianRows(int n, double floor, double slope,
                                         std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> point(5.0, 200.0), sd(0.0, 3.0);
  std::normal_distribution<double> z(0.0, 1.0);
  std::vector<CalibrationRow> rows;
  for (int i = 0; i < n; ++i) {
    CalibrationRow r;
    r.point = point(rng);
    r.sd = sd(rng);
    const double s = std::sqrt(r.sd * r.sd + floor * floor +
                               slope * slope * r.point * r.point);
    r.truth = r.point + s * z(rng);
    rows.push_back(r);
  }
  return rows;
}

double Coverage(const IntervalCalibration& cal, const std::string& q,
                const std::vector<CalibrationRow>& rows, double central) {
  int in = 0;
  for (const CalibrationRow& r : rows) {
    const PredictiveQuantiles p = cal.Predict(q, "c", r.point, r.sd, -1e9);
    in += p.at((1 - central) / 2) <= r.truth &&
          r.truth <= p.at((1 + central) / 2);
  }
  return static_cast<double>(in) / rows.size();
}

TEST(IntervalCalibrationTest, RecoversAKnownErrorScaleAndCoversFreshData) {
  const DiscrepancyClass c = FitDiscrepancyClass(
      "q", "c", GaussianRows(20000, 4.0, 0.1, 1), IntervalCalibrationOptions{});
  EXPECT_NEAR(c.floor, 4.0, 0.4);
  EXPECT_NEAR(c.slope, 0.1, 0.006);
  EXPECT_NEAR(c.z[1], -1.645, 0.06);
  EXPECT_NEAR(c.z[7], 1.645, 0.06);
  IntervalCalibration cal;
  cal.Add(c);
  const auto fresh = GaussianRows(20000, 4.0, 0.1, 2);
  for (double central : {0.5, 0.8, 0.9, 0.95})
    EXPECT_NEAR(Coverage(cal, "q", fresh, central), central, 0.015) << central;
}

TEST(IntervalCalibrationTest, DaysLeftOutCoverADayTheFitHasNotSeen) {
  // Each day's model error has its own scale (a log-normal factor of sd
  // 0.6 around a floor of 10), and a class holds 60 rows a day on 6 days.
  // Standardised in sample, the fitted scale follows those 6 days, and a
  // new day is covered less often than the level says; with each day
  // standardised by the fit without it, the quantiles carry the days'
  // spread. Averaged over 300 fits, each judged on 8 new days (in sample
  // 0.877, left out 0.896 when written).
  std::mt19937_64 rng(11);
  std::lognormal_distribution<double> day_factor(0.0, 0.6);
  std::normal_distribution<double> z(0.0, 1.0);
  auto day = [&](int group) {
    const double f = 10.0 * day_factor(rng);
    std::vector<CalibrationRow> rows(60);
    for (CalibrationRow& r : rows) {
      r.point = 50.0;
      r.sd = 1.0;
      r.truth = r.point + std::hypot(1.0, f) * z(rng);
      r.group = group;
    }
    return rows;
  };
  IntervalCalibrationOptions left_out, in_sample;
  left_out.min_rows = 100;
  in_sample.min_rows = 100;
  in_sample.min_days_left_out = 0;
  double cover_left_out = 0.0, cover_in_sample = 0.0;
  const int fits = 300, new_days = 8;
  for (int k = 0; k < fits; ++k) {
    std::vector<CalibrationRow> training;
    for (int g = 0; g < 6; ++g) {
      const std::vector<CalibrationRow> d = day(g);
      training.insert(training.end(), d.begin(), d.end());
    }
    IntervalCalibration a, b;
    a.Add(FitDiscrepancyClass("q", "c", training, left_out));
    b.Add(FitDiscrepancyClass("q", "c", training, in_sample));
    // Same floor and slope either way: only z's quantiles differ.
    EXPECT_EQ(a.classes()[0].floor, b.classes()[0].floor);
    for (int g = 0; g < new_days; ++g) {
      const std::vector<CalibrationRow> fresh = day(100 + g);
      cover_left_out += Coverage(a, "q", fresh, 0.9);
      cover_in_sample += Coverage(b, "q", fresh, 0.9);
    }
  }
  cover_left_out /= fits * new_days;
  cover_in_sample /= fits * new_days;
  EXPECT_LT(cover_in_sample, 0.885);
  EXPECT_NEAR(cover_left_out, 0.9, 0.01);
  EXPECT_GT(cover_left_out, cover_in_sample + 0.01);
}

TEST(IntervalCalibrationTest, FewerDaysThanTheMinimumStandardiseInSample) {
  // Two days only: the left-out fit would rest on one day, so the
  // quantiles are the in-sample ones, to the bit.
  std::vector<CalibrationRow> rows = GaussianRows(2000, 4.0, 0.1, 7);
  for (size_t i = 0; i < rows.size(); ++i) rows[i].group = i % 2;
  IntervalCalibrationOptions in_sample;
  in_sample.min_days_left_out = 0;
  const DiscrepancyClass a =
      FitDiscrepancyClass("q", "c", rows, IntervalCalibrationOptions{});
  const DiscrepancyClass b = FitDiscrepancyClass("q", "c", rows, in_sample);
  EXPECT_EQ(a.z, b.z);
  for (size_t i = 0; i < rows.size(); ++i) rows[i].group = i % 3;
  const DiscrepancyClass c =
      FitDiscrepancyClass("q", "c", rows, IntervalCalibrationOptions{});
  EXPECT_NE(a.z, c.z);
  IntervalCalibrationOptions bad;
  bad.min_days_left_out = 1;
  EXPECT_THROW(FitDiscrepancyClass("q", "c", rows, bad), OptionError);
}

TEST(IntervalCalibrationTest, HeavyTailsAndSkewAreKeptByTheEmpiricalQuantiles) {
  // A skewed, heavy-tailed error (log-normal minus its median): a Gaussian
  // with the same scale would miss the coverage; the empirical quantiles
  // of the standardised residuals do not.
  auto rows = [](int n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> point(10.0, 100.0);
    std::lognormal_distribution<double> e(0.0, 0.9);
    std::vector<CalibrationRow> out;
    for (int i = 0; i < n; ++i) {
      CalibrationRow r;
      r.point = point(rng);
      r.sd = 1.0;
      r.truth = r.point + 0.2 * r.point * (e(rng) - 1.0);
      out.push_back(r);
    }
    return out;
  };
  IntervalCalibration cal;
  cal.Add(FitDiscrepancyClass("q", "c", rows(20000, 3),
                              IntervalCalibrationOptions{}));
  const auto fresh = rows(20000, 4);
  for (double central : {0.5, 0.9, 0.95})
    EXPECT_NEAR(Coverage(cal, "q", fresh, central), central, 0.015) << central;
  // Skewed: the upper tail is longer than the lower.
  const DiscrepancyClass& c = cal.classes()[0];
  EXPECT_GT(c.z[7] - c.z[4], 1.5 * (c.z[4] - c.z[1]));
}

TEST(IntervalCalibrationTest, TotalsOfCorrelatedErrorsGetWiderIntervals) {
  // 20 lane-cycles per interval, each with a 10 veh s error: independent,
  // a total's error has sd 10 sqrt(20) = 45; with a shared interval-wide
  // error (correlation 0.5) it has sd about 10 sqrt(20 + 0.5 * 380) = 145.
  // Fitted on totals, the calibration must see the difference.
  auto totals = [](double rho, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> z(0.0, 1.0);
    std::vector<CalibrationRow> out;
    for (int i = 0; i < 4000; ++i) {
      const double shared = z(rng);
      double point = 0.0, truth = 0.0, var = 0.0;
      for (int k = 0; k < 20; ++k) {
        const double p = 100.0;
        const double e =
            10.0 * (std::sqrt(rho) * shared + std::sqrt(1 - rho) * z(rng));
        point += p;
        truth += p + e;
        var += 1.0;  // a posterior sd of 1 per lane-cycle, independent
      }
      out.push_back({point, std::sqrt(var), truth});
    }
    return out;
  };
  IntervalCalibration independent, correlated;
  independent.Add(FitDiscrepancyClass("t", "c", totals(0.0, 5),
                                      IntervalCalibrationOptions{}));
  correlated.Add(FitDiscrepancyClass("t", "c", totals(0.5, 6),
                                     IntervalCalibrationOptions{}));
  auto width = [](const IntervalCalibration& c) {
    const PredictiveQuantiles p = c.Predict("t", "c", 2000.0, 4.5, -1e9);
    return p.at(0.95) - p.at(0.05);
  };
  EXPECT_NEAR(width(independent), 2 * 1.645 * std::hypot(44.7, 4.5), 15.0);
  EXPECT_GT(width(correlated), 2.5 * width(independent));
  EXPECT_NEAR(Coverage(correlated, "t", totals(0.5, 7), 0.9), 0.9, 0.03);
}

TEST(IntervalCalibrationTest, PredictClampsAndRefusesUnknownClasses) {
  IntervalCalibration cal;
  cal.Add({"max_queue_m",
           "in_range",
           5.0,
           0.0,
           {-2, -1.6, -1.3, -0.7, 0, 0.7, 1.3, 1.6, 2},
           1000});
  const PredictiveQuantiles p = cal.Predict("max_queue_m", "in_range", 2.0, 0);
  ASSERT_TRUE(p.valid);
  EXPECT_EQ(p.at(0.05), 0.0);  // 2 - 1.6 x 5 clamped at 0
  EXPECT_DOUBLE_EQ(p.at(0.95), 2.0 + 1.6 * 5.0);
  EXPECT_FALSE(cal.Predict("max_queue_m", "oversaturated", 2.0, 0).valid);
  EXPECT_FALSE(cal.Predict("max_queue_m", "in_range", NAN, 0).valid);
}

// The error classes: oversaturated before beyond the range; the delay's
// oversaturated class split by the estimated queue's length, at_storage
// first; the queue's not split (predictive_intervals.h says why).
TEST(PredictiveIntervalsTest, ClassesFromTheFlags) {
  for (const char* q : {"max_queue_m", "delay_veh_s"}) {
    EXPECT_EQ(LaneCycleErrorClass(q, 0), "in_range");
    EXPECT_EQ(LaneCycleErrorClass(q, kFlagBeyondRange), "beyond_range");
    EXPECT_EQ(LaneCycleErrorClass(q, kFlagBeyondRange | kFlagLongQueue),
              "beyond_range");
    EXPECT_EQ(LaneCycleErrorClass(q, kFlagAtStorage), "in_range");
    EXPECT_EQ(LaneCycleErrorClass(q, kFlagOversaturated), "oversaturated");
  }
  const unsigned over = kFlagOversaturated;
  EXPECT_EQ(LaneCycleErrorClass("max_queue_m", over | kFlagAtStorage),
            "oversaturated");
  EXPECT_EQ(LaneCycleErrorClass("delay_veh_s", over | kFlagBeyondRange),
            "oversaturated_beyond_range");
  EXPECT_EQ(LaneCycleErrorClass("delay_veh_s",
                                over | kFlagBeyondRange | kFlagLongQueue),
            "oversaturated_long");
  EXPECT_EQ(
      LaneCycleErrorClass("delay_veh_s", over | kFlagBeyondRange |
                                             kFlagLongQueue | kFlagAtStorage),
      "oversaturated_at_storage");
  // nearly_cleared splits the jams just past the range, and only those.
  const unsigned near = over | kFlagNearlyCleared;
  EXPECT_EQ(LaneCycleErrorClass("delay_veh_s", near | kFlagBeyondRange),
            "oversaturated_beyond_range_nearly_cleared");
  EXPECT_EQ(LaneCycleErrorClass("delay_veh_s", near), "oversaturated");
  EXPECT_EQ(LaneCycleErrorClass("delay_veh_s",
                                near | kFlagBeyondRange | kFlagLongQueue),
            "oversaturated_long");
  EXPECT_EQ(LaneCycleErrorClass("max_queue_m", near | kFlagBeyondRange),
            "oversaturated");
  EXPECT_EQ(ParentErrorClass("oversaturated_long"), "oversaturated");
  EXPECT_EQ(ParentErrorClass("oversaturated_beyond_range_nearly_cleared"),
            "oversaturated_beyond_range");
  EXPECT_EQ(ParentErrorClass("oversaturated_beyond_range"), "oversaturated");
  EXPECT_EQ(ParentErrorClass("beyond_range"), "beyond_range");
}

// A calibration fitted before the split (the three classes only) still
// gives every oversaturated lane-cycle its interval, from the parent class.
TEST(PredictiveIntervalsTest, AFinerClassFallsBackToItsParent) {
  IntervalCalibration cal;
  cal.Add({"delay_veh_s",
           "oversaturated",
           10.0,
           0.0,
           {-2, -1.6, -1.3, -0.7, 0, 0.7, 1.3, 1.6, 2},
           1000});
  cal.Add({"delay_veh_s",
           "oversaturated_long",
           100.0,
           0.0,
           {-2, -1.6, -1.3, -0.7, 0, 0.7, 1.3, 1.6, 2},
           1000});
  std::vector<LaneCycleEstimate> e(4);
  e[0].flags = kFlagOversaturated | kFlagBeyondRange;  // not in cal: parent
  e[1].flags = kFlagOversaturated | kFlagBeyondRange | kFlagLongQueue;
  e[2].flags = kFlagBeyondRange;  // no such class, and no parent
  // Two levels up: neither it nor its parent is in the calibration.
  e[3].flags = kFlagOversaturated | kFlagBeyondRange | kFlagNearlyCleared;
  for (LaneCycleEstimate& x : e) x.delay_veh_s.mean = 500.0;
  std::vector<IntervalReward> none;
  AttachPredictiveIntervals(cal, &e, &none);
  ASSERT_TRUE(e[0].delay_predictive.valid);
  EXPECT_DOUBLE_EQ(e[0].delay_predictive.at(0.95), 500.0 + 1.6 * 10.0);
  ASSERT_TRUE(e[1].delay_predictive.valid);
  EXPECT_DOUBLE_EQ(e[1].delay_predictive.at(0.95), 500.0 + 1.6 * 100.0);
  EXPECT_FALSE(e[2].delay_predictive.valid);
  ASSERT_TRUE(e[3].delay_predictive.valid);
  EXPECT_DOUBLE_EQ(e[3].delay_predictive.at(0.95), 500.0 + 1.6 * 10.0);
  // With the beyond-range class present, that is the nearer ancestor.
  cal.Add({"delay_veh_s",
           "oversaturated_beyond_range",
           40.0,
           0.0,
           {-2, -1.6, -1.3, -0.7, 0, 0.7, 1.3, 1.6, 2},
           1000});
  AttachPredictiveIntervals(cal, &e, &none);
  EXPECT_DOUBLE_EQ(e[3].delay_predictive.at(0.95), 500.0 + 1.6 * 40.0);
}

// The Ceres default is its own fit, with every class the flags can give
// (the point estimates carry the queue-length flags too), and DefaultFor
// picks by model and method.
TEST(IntervalCalibrationTest, TheCeresPointEstimatesHaveTheirOwnDefault) {
  const IntervalCalibration d = IntervalCalibration::Default();
  const IntervalCalibration c = IntervalCalibration::DefaultCeres();
  for (const char* q : {"max_queue_m", "delay_veh_s"})
    for (const char* k : {"in_range", "beyond_range", "oversaturated"})
      EXPECT_TRUE(c.HasClass(q, k)) << q << " " << k;
  for (const char* k : {"in_range", "oversaturated"})
    EXPECT_TRUE(c.HasClass("interval_delay_veh_s", k)) << k;
  // A point estimate has no posterior sd: its interval is the model error.
  const PredictiveQuantiles pc = c.Predict("max_queue_m", "in_range", 50, 0);
  const PredictiveQuantiles pd = d.Predict("max_queue_m", "in_range", 50, 0);
  ASSERT_TRUE(pc.valid && pd.valid);
  EXPECT_NE(pc.at(0.95) - pc.at(0.05), pd.at(0.95) - pd.at(0.05));
  auto same = [](const IntervalCalibration& a, const IntervalCalibration& b) {
    if (a.classes().size() != b.classes().size()) return false;
    for (size_t i = 0; i < a.classes().size(); ++i)
      if (a.classes()[i].name != b.classes()[i].name ||
          a.classes()[i].floor != b.classes()[i].floor)
        return false;
    return true;
  };
  EXPECT_TRUE(same(IntervalCalibration::DefaultFor(true, true), d));
  EXPECT_TRUE(same(IntervalCalibration::DefaultFor(true, false), c));
  EXPECT_TRUE(IntervalCalibration::DefaultFor(false, true).empty());
  EXPECT_TRUE(IntervalCalibration::DefaultFor(false, false).empty());
}

TEST(IntervalCalibrationTest, JsonRoundTripAndTheDefaultCoversEveryClass) {
  const IntervalCalibration d = IntervalCalibration::Default();
  for (const char* q : {"max_queue_m", "delay_veh_s"})
    for (const char* c : {"in_range", "beyond_range", "oversaturated"})
      EXPECT_TRUE(d.Predict(q, c, 50.0, 2.0).valid) << q << " " << c;
  for (const char* c : {"oversaturated_beyond_range",
                        "oversaturated_beyond_range_nearly_cleared",
                        "oversaturated_long", "oversaturated_at_storage"})
    EXPECT_TRUE(d.HasClass("delay_veh_s", c)) << c;
  for (const char* c : {"in_range", "oversaturated"})
    EXPECT_TRUE(d.Predict("interval_delay_veh_s", c, 5000.0, 100.0).valid);
  const std::string path = testing::ScratchDir() + "/cal.json";
  d.WriteJson(path, "test");
  const IntervalCalibration back = IntervalCalibration::ReadJson(path);
  ASSERT_EQ(back.classes().size(), d.classes().size());
  for (size_t i = 0; i < d.classes().size(); ++i) {
    EXPECT_EQ(back.classes()[i].name, d.classes()[i].name);
    EXPECT_NEAR(back.classes()[i].floor, d.classes()[i].floor, 1e-9);
    EXPECT_NEAR(back.classes()[i].z[7], d.classes()[i].z[7], 1e-9);
  }
}

}  // namespace
}  // namespace d2tsc
