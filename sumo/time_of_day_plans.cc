#include "sumo/time_of_day_plans.h"

#include <cmath>
#include <string>

#include "estimation/io/csv_reader.h"
#include "estimation/io/input_error.h"

namespace d2tsc {

std::vector<TimeOfDayPlan> ReadTimeOfDayPlans(
    const std::string& path, const Intersection& intersection) {
  CsvReader csv(path);
  std::vector<std::string> expected = {"begin_h", "cycle_s"};
  for (const Phase& p : intersection.phases) expected.push_back(p.id);
  const int phases = static_cast<int>(intersection.phases.size());
  csv.RequireHeader(expected);
  std::vector<TimeOfDayPlan> plans;
  while (csv.Next()) {
    TimeOfDayPlan t;
    const double begin_h = csv.Number(0);
    t.begin_s = begin_h * 3600.0;
    t.cycle_s = csv.Number(1);
    auto fail = [&](int col, const std::string& why) {
      throw InputError(path, csv.line(), expected[col], csv.Text(col), why);
    };
    if (plans.empty() && begin_h != 0)
      fail(0, "the first period must begin at 0");
    if (!plans.empty() && !(t.begin_s > plans.back().begin_s))
      fail(0, "periods must be in increasing begin_h");
    if (!(begin_h < 24)) fail(0, "must be below 24");
    if (!(t.cycle_s > 0)) fail(1, "must be positive");
    for (int p = 0; p < phases; ++p) {
      const double w = csv.Number(2 + p);
      if (w < 0) fail(2 + p, "must be >= 0");
      t.splits.push_back(w);
    }
    plans.push_back(t);
  }
  if (plans.empty())
    throw InputError(path, 0, "", "", "no plan: give at least one period");
  return plans;
}

const TimeOfDayPlan& PlanAt(const std::vector<TimeOfDayPlan>& plans,
                            double time_s) {
  const double t = std::fmod(std::fmod(time_s, 86400.0) + 86400.0, 86400.0);
  size_t k = 0;
  while (k + 1 < plans.size() && plans[k + 1].begin_s <= t) ++k;
  return plans[k];
}

}  // namespace d2tsc
