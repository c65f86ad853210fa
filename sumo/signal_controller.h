// SignalController: chooses the next timing plan from the coarse state of the
// last interval, as a field controller would (DESIGN.md §12). The closed loop
// asks every 300 s; the plan takes effect at the next cycle boundary. Learned
// policies implement the same interface.
#ifndef D2TSC_SUMO_SIGNAL_CONTROLLER_H_
#define D2TSC_SUMO_SIGNAL_CONTROLLER_H_

#include <memory>
#include <string>
#include <vector>

#include "estimation/io/intersection.h"
#include "sumo/time_of_day_plans.h"

namespace d2tsc {

// What the field detectors report for the last interval.
struct CoarseState {
  double time_s = 0.0;  // end of the interval
  double interval_s = 300.0;
  std::vector<double> flow_veh;  // per lane, stop-line flow in the interval
  std::vector<double> mean_count_veh;  // per lane, mean 5-s count
  std::vector<double> max_count_veh;   // per lane, max 5-s count
  int phase_order = 0;                 // order that will run
  std::vector<double> last_green_s;  // greens of the plan that ran, by position
  double last_cycle_s = 0.0;
};

struct TimingPlan {
  double cycle_s = 0.0;
  std::vector<double> green_s;  // by position in the phase order
};

class SignalController {
 public:
  virtual ~SignalController() = default;
  virtual std::string name() const = 0;
  virtual TimingPlan NextPlan(const CoarseState& state) = 0;
};

struct ControllerOptions {
  double fixed_cycle_s = 120.0;  // fixed plan and max-pressure: cycle
  // Per lane, veh/s of green: flow ratios (webster), capacities (balance),
  // pressures (max-pressure). Field value: the median fitted v_s of cycles
  // with long queues in d2tsc infer's estimates of the historical days.
  double saturation_flow_veh_s = 0.5;
  // webster: start-up lost time per phase, s, added to the clearance in
  // Webster's lost time L.
  double startup_lost_s = 0.0;
  double target_saturation = 0.9;  // balance: target degree of saturation
  double max_cycle_step_s = 10.0;  // balance: largest cycle change per plan
  // webster, balance: the longest cycle they may choose, s, as an engineer
  // sets a site's maximum (SCATS's CL max); 0 = the intersection's limit.
  // Past the cycle at which short turn bays spill back, a longer cycle
  // loses capacity instead of gaining it (BENCHMARKS.md, issue 15).
  double max_cycle_s = 0.0;
  // tod: the plan of each period of the day (ReadTimeOfDayPlans).
  std::vector<TimeOfDayPlan> time_of_day_plans;
  void Validate() const;
};

// kind: "fixed", "webster", "balance", "max-pressure", "tod" or
// "max-pressure-tod" (max-pressure's splits on the plan table's cycles); the
// last two need options.time_of_day_plans. Throws OptionError otherwise.
// The controllers that run a plan table (options.time_of_day_plans):
// "tod" and "max-pressure-tod".
bool ControllerReadsPlans(const std::string& kind);

std::unique_ptr<SignalController> MakeController(
    const std::string& kind, const Intersection& intersection,
    const ControllerOptions& options);

// Rounds greens to whole seconds, enforces minimum greens and makes the
// greens, yellows and all-reds add up to the cycle, which is clamped to the
// intersection's bounds. Shared by every controller.
TimingPlan FeasiblePlan(const Intersection& intersection, double cycle_s,
                        const std::vector<double>& weights);

}  // namespace d2tsc

#endif  // D2TSC_SUMO_SIGNAL_CONTROLLER_H_
