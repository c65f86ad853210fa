#include "sumo/signal_controller.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "estimation/io/input_error.h"

namespace d2tsc {

void ControllerOptions::Validate() const {
  if (!(fixed_cycle_s > 0))
    throw OptionError("fixed_cycle_s", "must be positive");
  if (!(saturation_flow_veh_s > 0))
    throw OptionError("saturation_flow_veh_s", "must be positive");
  if (!(target_saturation > 0 && target_saturation < 1))
    throw OptionError("target_saturation", "must be in (0, 1)");
  if (!(max_cycle_step_s > 0))
    throw OptionError("max_cycle_step_s", "must be positive");
  if (!(startup_lost_s >= 0))
    throw OptionError("startup_lost_s", "must be >= 0");
  if (!(max_cycle_s >= 0))
    throw OptionError("max_cycle_s", "must be >= 0 (0: the intersection's)");
}

TimingPlan FeasiblePlan(const Intersection& x, double cycle_s,
                        const std::vector<double>& weights) {
  const TimingLimits& lim = x.limits;
  const int P = x.phases_per_cycle();
  const double lost = x.lost_time_s();
  const double min_cycle =
      std::max(lim.min_cycle_s, lost + P * lim.min_green_s);
  TimingPlan plan;
  plan.cycle_s = std::round(
      std::clamp(cycle_s, min_cycle, std::max(min_cycle, lim.max_cycle_s)));
  const double effective = plan.cycle_s - lost;
  // Share what is left above the minimum greens by the weights.
  const double spare = effective - P * lim.min_green_s;
  double total = 0.0;
  for (double w : weights) total += std::max(0.0, w);
  plan.green_s.resize(P);
  double used = 0.0;
  for (int p = 0; p < P; ++p) {
    const double share =
        total > 0 ? std::max(0.0, weights[p]) / total : 1.0 / P;
    plan.green_s[p] = p + 1 < P
                          ? lim.min_green_s + std::floor(spare * share + 0.5)
                          : effective - used;
    if (p + 1 < P) used += plan.green_s[p];
  }
  // Rounding can push the last green below the minimum: take from the
  // largest other green.
  while (plan.green_s[P - 1] < lim.min_green_s) {
    const int big = static_cast<int>(
        std::max_element(plan.green_s.begin(), plan.green_s.end() - 1) -
        plan.green_s.begin());
    plan.green_s[big] -= 1;
    plan.green_s[P - 1] += 1;
  }
  return plan;
}

namespace {

// The cycle limit of webster and balance: the site's maximum if set.
double MaxCycle(const Intersection& x, const ControllerOptions& o) {
  return o.max_cycle_s > 0 ? std::min(o.max_cycle_s, x.limits.max_cycle_s)
                           : x.limits.max_cycle_s;
}

// Largest flow ratio y = flow rate / saturation flow over each phase's lanes.
std::vector<double> FlowRatios(const Intersection& x, const CoarseState& s,
                               double sat) {
  const PhaseOrder& order = x.phase_orders[s.phase_order];
  std::vector<double> y(order.phases.size(), 0.0);
  for (size_t p = 0; p < order.phases.size(); ++p)
    for (int l : x.phases[order.phases[p]].lanes)
      y[p] = std::max(y[p], s.flow_veh[l] / s.interval_s / sat);
  return y;
}

class FixedController : public SignalController {
 public:
  FixedController(const Intersection& x, const ControllerOptions& o)
      : x_(x), o_(o) {}
  std::string name() const override { return "fixed"; }
  TimingPlan NextPlan(const CoarseState& s) override {
    // The background plan: splits by the phases' lane counts.
    const PhaseOrder& order = x_.phase_orders[s.phase_order];
    std::vector<double> w;
    for (int ph : order.phases)
      w.push_back(static_cast<double>(x_.phases[ph].lanes.size()));
    return FeasiblePlan(x_, o_.fixed_cycle_s, w);
  }

 private:
  const Intersection& x_;
  ControllerOptions o_;
};

// Webster (1958): C0 = (1.5 L + 5) / (1 - Y), greens proportional to y; L
// is the clearances plus the start-up lost time of every phase.
class WebsterController : public SignalController {
 public:
  WebsterController(const Intersection& x, const ControllerOptions& o)
      : x_(x), o_(o) {}
  std::string name() const override { return "webster"; }
  TimingPlan NextPlan(const CoarseState& s) override {
    const std::vector<double> y = FlowRatios(x_, s, o_.saturation_flow_veh_s);
    const double Y = std::accumulate(y.begin(), y.end(), 0.0);
    const double lost = x_.lost_time_s(s.phase_order) +
                        x_.phases_per_cycle() * o_.startup_lost_s;
    const double longest = MaxCycle(x_, o_);
    const double cycle =
        Y < 0.95 ? std::min((1.5 * lost + 5.0) / (1.0 - Y), longest) : longest;
    return FeasiblePlan(x_, cycle, y);
  }

 private:
  const Intersection& x_;
  ControllerOptions o_;
};

// Saturation balance in the spirit of SCATS. The degree of saturation of a
// phase is the flow it passed over what its green could pass at saturation,
// DS = flow / (s g / C x interval), on its busiest lane; a lane whose 5-s
// counts filled the camera range counts as saturated whatever its flow (a
// queue that spills back caps the flow it can show). Splits move greens
// towards equal DS (new weight DS x g), and the cycle moves by at most
// max_cycle_step_s per plan, up while the critical DS is above the target,
// down while it is well below.
class BalanceController : public SignalController {
 public:
  BalanceController(const Intersection& x, const ControllerOptions& o)
      : x_(x), o_(o) {}
  std::string name() const override { return "balance"; }
  TimingPlan NextPlan(const CoarseState& s) override {
    const PhaseOrder& order = x_.phase_orders[s.phase_order];
    const int P = static_cast<int>(order.phases.size());
    const double cycle = s.last_cycle_s > 0 ? s.last_cycle_s : o_.fixed_cycle_s;
    std::vector<double> green = s.last_green_s;
    if (static_cast<int>(green.size()) != P)
      green.assign(P, (cycle - P * 5.0) / P);
    std::vector<double> ds(P, 0.0), weight(P, 0.0);
    double critical = 0.0;
    for (int p = 0; p < P; ++p) {
      const double capacity = o_.saturation_flow_veh_s * green[p] / cycle *
                              s.interval_s;  // per lane
      for (int l : x_.phases[order.phases[p]].lanes) {
        double d = capacity > 0 ? s.flow_veh[l] / capacity : 0.0;
        if (l < static_cast<int>(s.max_count_veh.size()) &&
            s.max_count_veh[l] >= 0.9 * x_.lanes[l].capacity_veh())
          d = std::max(d, 1.1);
        ds[p] = std::max(ds[p], d);
      }
      weight[p] = std::max(ds[p], 0.05) * green[p];
      critical = std::max(critical, ds[p]);
    }
    double next = cycle;
    if (critical > o_.target_saturation) next += o_.max_cycle_step_s;
    if (critical < o_.target_saturation - 0.15) next -= o_.max_cycle_step_s;
    return FeasiblePlan(x_, std::min(next, MaxCycle(x_, o_)), weight);
  }

 private:
  const Intersection& x_;
  ControllerOptions o_;
};

// Cyclic max-pressure (Le et al. 2015, Transp. Res. C 58): a fixed cycle
// whose greens are shared in proportion to the phases' pressures. A phase's
// pressure sums, over its lanes, the queue times the saturation flow; the
// exits of an isolated junction are taken as empty, so the downstream term
// is 0. The queue of a lane is its mean 5-s camera count over the interval
// (what the field detector gives; it also holds moving vehicles, as every
// camera-based max-pressure does). The cycle is fixed_cycle_s, or for
// "max-pressure-tod" the cycle of the plan table's period: max-pressure's
// splits on the time-of-day cycles.
class MaxPressureController : public SignalController {
 public:
  MaxPressureController(const Intersection& x, const ControllerOptions& o,
                        bool tod_cycles)
      : x_(x), o_(o), tod_cycles_(tod_cycles) {}
  std::string name() const override {
    return tod_cycles_ ? "max-pressure-tod" : "max-pressure";
  }
  TimingPlan NextPlan(const CoarseState& s) override {
    const PhaseOrder& order = x_.phase_orders[s.phase_order];
    std::vector<double> pressure(order.phases.size(), 0.0);
    for (size_t p = 0; p < order.phases.size(); ++p)
      for (int l : x_.phases[order.phases[p]].lanes)
        if (l < static_cast<int>(s.mean_count_veh.size()))
          pressure[p] += s.mean_count_veh[l] * o_.saturation_flow_veh_s;
    const double cycle = tod_cycles_
                             ? PlanAt(o_.time_of_day_plans, s.time_s).cycle_s
                             : o_.fixed_cycle_s;
    return FeasiblePlan(x_, cycle, pressure);
  }

 private:
  const Intersection& x_;
  ControllerOptions o_;
  bool tod_cycles_;
};

// A plan table by time of day: the fixed plan of the period the next
// interval begins in.
class TimeOfDayController : public SignalController {
 public:
  TimeOfDayController(const Intersection& x, const ControllerOptions& o)
      : x_(x), o_(o) {}
  std::string name() const override { return "tod"; }
  TimingPlan NextPlan(const CoarseState& s) override {
    const TimeOfDayPlan& t = PlanAt(o_.time_of_day_plans, s.time_s);
    std::vector<double> w;
    for (int ph : x_.phase_orders[s.phase_order].phases)
      w.push_back(t.splits[ph]);
    return FeasiblePlan(x_, t.cycle_s, w);
  }

 private:
  const Intersection& x_;
  ControllerOptions o_;
};

}  // namespace

bool ControllerReadsPlans(const std::string& kind) {
  return kind == "tod" || kind == "max-pressure-tod";
}

std::unique_ptr<SignalController> MakeController(const std::string& kind,
                                                 const Intersection& x,
                                                 const ControllerOptions& o) {
  o.Validate();
  if (kind == "fixed") return std::make_unique<FixedController>(x, o);
  if (kind == "webster") return std::make_unique<WebsterController>(x, o);
  if (kind == "balance") return std::make_unique<BalanceController>(x, o);
  if (kind == "max-pressure")
    return std::make_unique<MaxPressureController>(x, o, false);
  if (ControllerReadsPlans(kind)) {
    if (o.time_of_day_plans.empty())
      throw OptionError("plans",
                        "the " + kind + " controller needs a plan table");
    for (const TimeOfDayPlan& t : o.time_of_day_plans)
      if (static_cast<int>(t.splits.size()) != x.phases_per_cycle())
        throw OptionError(
            "plans", "a plan has " + std::to_string(t.splits.size()) +
                         " splits for " + std::to_string(x.phases_per_cycle()) +
                         " phases");
    if (kind == "max-pressure-tod")
      return std::make_unique<MaxPressureController>(x, o, true);
    return std::make_unique<TimeOfDayController>(x, o);
  }
  throw OptionError(
      "controller",
      "unknown controller '" + kind +
          "' (fixed|webster|balance|max-pressure|tod|max-pressure-tod)");
}

}  // namespace d2tsc
