// Time-of-day plans: the fixed timing plan of each period of the day, as a
// field controller's plan table holds them (for example an AM peak, midday,
// PM peak and night plan). The "tod" controller runs them; the table is
// found by search on training days (experiments/best_fixed_plans.sh).
//
// plans.csv: a header `begin_h,cycle_s,split_1,...,split_P` and one row per
// period, sorted by begin_h, the first at 0. split_p weighs the green of the
// p-th phase of the running phase order (any scale: the greens above the
// minimums are shared in proportion). A period runs from its begin_h to the
// next one's.
#ifndef D2TSC_SUMO_TIME_OF_DAY_PLANS_H_
#define D2TSC_SUMO_TIME_OF_DAY_PLANS_H_

#include <string>
#include <vector>

namespace d2tsc {

struct TimeOfDayPlan {
  double begin_s = 0.0;        // start of the period, s after midnight
  double cycle_s = 0.0;        // the period's cycle
  std::vector<double> splits;  // green weights by position in the order
};

// Reads plans.csv for an intersection of `phases` phases per cycle. Throws
// InputError naming file, line, column and value: a bad number, a split
// count that is not `phases`, a negative split, begin_h out of order or the
// first not at 0.
std::vector<TimeOfDayPlan> ReadTimeOfDayPlans(const std::string& path,
                                              int phases);

// The plan of the period that contains time_s (plans sorted, first at 0).
const TimeOfDayPlan& PlanAt(const std::vector<TimeOfDayPlan>& plans,
                            double time_s);

}  // namespace d2tsc

#endif  // D2TSC_SUMO_TIME_OF_DAY_PLANS_H_
