// Time-of-day plans: the fixed timing plan of each period of the day, as a
// field controller's plan table holds them (for example an AM peak, midday,
// PM peak and night plan). The "tod" controller runs them; the table is
// found by search on training days (experiments/best_fixed_plans.sh).
//
// plans.csv: a header `begin_h,cycle_s,<phase id>,...` (every phase of
// intersection.json, in its order) and one row per period, sorted by
// begin_h, the first at 0. A phase's column weighs its green (any scale: the
// greens above the minimums are shared in proportion), whichever phase
// order runs. A period runs from its begin_h to the next one's.
#ifndef D2TSC_SUMO_TIME_OF_DAY_PLANS_H_
#define D2TSC_SUMO_TIME_OF_DAY_PLANS_H_

#include <string>
#include <vector>

#include "estimation/io/intersection.h"

namespace d2tsc {

struct TimeOfDayPlan {
  double begin_s = 0.0;        // start of the period, s after midnight
  double cycle_s = 0.0;        // the period's cycle
  std::vector<double> splits;  // green weight of each phase, by phase index
};

// Reads plans.csv for `intersection`. Throws InputError naming file, line,
// column and value: a header without every phase, a bad number, a negative
// split, begin_h out of order or the first not at 0.
std::vector<TimeOfDayPlan> ReadTimeOfDayPlans(const std::string& path,
                                              const Intersection& intersection);

// The plan of the period that contains time_s (plans sorted, first at 0).
const TimeOfDayPlan& PlanAt(const std::vector<TimeOfDayPlan>& plans,
                            double time_s);

}  // namespace d2tsc

#endif  // D2TSC_SUMO_TIME_OF_DAY_PLANS_H_
