#include "estimation/validation/synthetic_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "estimation/io/csv_reader.h"

namespace d2tsc {
namespace {

// The share of a day's lane-cycles whose true arrivals v_n T_c are a whole
// number of vehicles, and their mean v_n.
struct ArrivalCounts {
  double whole_share = 0.0, mean_v_n = 0.0;
  int rows = 0;
};

ArrivalCounts ReadArrivals(bool poisson, const std::string& name) {
  SyntheticDayOptions o;
  o.hours = 3.0;
  o.start_s = 6 * 3600.0;
  o.seed = 5;
  o.newell = true;
  o.poisson_arrivals = poisson;
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("d2tsc_synth_" + name))
          .string();
  WriteSyntheticDay(FourArmIntersection(), o, dir);
  CsvReader csv(dir + "/truth_lane_cycles.csv");
  const int v_n = csv.ColumnIndex("v_n_veh_s"), red = csv.ColumnIndex("red_s"),
            green = csv.ColumnIndex("green_s");
  ArrivalCounts a;
  int whole = 0;
  while (csv.Next()) {
    const double arrivals =
        csv.Number(v_n) * (csv.Number(red) + csv.Number(green));
    // The truth file keeps six significant digits.
    whole += std::abs(arrivals - std::round(arrivals)) <
             1e-5 * std::max(1.0, arrivals);
    a.mean_v_n += csv.Number(v_n);
    ++a.rows;
  }
  a.whole_share = static_cast<double>(whole) / a.rows;
  a.mean_v_n /= a.rows;
  std::filesystem::remove_all(dir);
  return a;
}

// With --poisson-arrivals every lane-cycle's arrivals are a count around the
// same rates; without, hardly any is.
TEST(SyntheticDataTest, PoissonArrivalsAreWholeCountsAroundTheSameRates) {
  const ArrivalCounts rate = ReadArrivals(false, "rate");
  const ArrivalCounts counts = ReadArrivals(true, "counts");
  ASSERT_GT(rate.rows, 500);
  EXPECT_EQ(counts.rows, rate.rows);
  EXPECT_LT(rate.whole_share, 0.05);
  EXPECT_EQ(counts.whole_share, 1.0);
  // A Poisson count's mean is its rate: the day's mean v_n within 5% (a few
  // thousand cycles of about 10 arrivals each).
  EXPECT_NEAR(counts.mean_v_n, rate.mean_v_n, 0.05 * rate.mean_v_n);
}

}  // namespace
}  // namespace d2tsc
