#include "sumo/closed_loop.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unordered_map>

#include "estimation/io/detector_log.h"
#include "estimation/io/estimate_writer.h"
#include "estimation/io/input_error.h"
#include "estimation/io/intersection.h"
#include "estimation/io/output_file.h"
#include "sumo/lane_cycle_truth.h"
#include "sumo/lane_observer.h"
#include "sumo/scenario.h"

namespace d2tsc {

void ClosedLoopOptions::Validate() const {
  if (day < 0) throw OptionError("day", "must be >= 0");
  if (!(hours > 0 && hours <= 48))
    throw OptionError("hours", "must be in (0, 48]");
  if (!(begin_hours >= 0 && begin_hours < hours))
    throw OptionError("begin_hours", "must be in [0, hours)");
  if (std::fmod(begin_hours * 3600.0, plan_interval_s) != 0.0)
    throw OptionError("begin_hours", "must start on a flow interval boundary");
  queue_truth.Validate();
  if (!(detection_range_m > 0))
    throw OptionError("detection_range_m", "must be positive");
  if (!(plan_interval_s > 0))
    throw OptionError("plan_interval_s", "must be positive");
  controller_options.Validate();
}

namespace {

// The phase order by time of day: left turns lead in the peaks.
int PhaseOrderAt(const Intersection& x, double t_s) {
  const double h = std::fmod(t_s / 3600.0, 24.0);
  const bool peak = (h >= 7.0 && h < 9.5) || (h >= 16.5 && h < 19.0);
  const auto lead = x.PhaseOrderIndex("lead");
  return peak && lead ? *lead : 0;
}

}  // namespace

ClosedLoopSummary RunClosedLoop(const std::string& scenario_dir,
                                const std::string& out_dir,
                                const ClosedLoopOptions& o,
                                std::unique_ptr<SignalController> controller) {
  o.Validate();
  const auto wall0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(out_dir);
  const Intersection x = ReadIntersection(scenario_dir + "/intersection.json");
  const ScenarioLayout layout = Layout(x);
  if (!controller)
    controller = MakeController(o.controller, x, o.controller_options);
  std::unique_ptr<SignalController> fixed =
      MakeController("fixed", x, o.controller_options);
  DemandOptions demand;
  demand.day = o.day;
  demand.seed = o.seed;
  demand.hours = o.hours;
  demand.demand_scale = o.demand_scale;
  demand.noise = o.demand_noise;
  WriteDemand(demand, out_dir + "/routes.rou.xml");
  std::filesystem::copy_file(scenario_dir + "/intersection.json",
                             out_dir + "/intersection.json",
                             std::filesystem::copy_options::overwrite_existing);

  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  libsumo::Simulation::start(
      {"sumo",
       "-n",
       scenario_dir + "/net.net.xml",
       "-r",
       out_dir + "/routes.rou.xml",
       "--seed",
       std::to_string((o.seed * 1000003ULL + o.day) % 2147483647ULL),
       "--step-length",
       "1",
       "--begin",
       std::to_string(static_cast<long>(o.begin_hours * 3600)),
       "--end",
       std::to_string(static_cast<long>(o.hours * 3600)),
       "--no-step-log",
       "true",
       "--no-warnings",
       "true",
       "--time-to-teleport",
       "-1",
       "--duration-log.disable",
       "true"});

  const int L = static_cast<int>(x.lanes.size());
  std::unordered_map<std::string, int> lane_of_sumo;
  std::vector<LaneObserver> observers;
  std::vector<std::string> approach_edge(L);
  for (int l = 0; l < L; ++l) {
    lane_of_sumo[layout.lanes[l].sumo_lane] = l;
    observers.emplace_back(l, layout.lanes[l].sumo_lane, o.detection_range_m);
    approach_edge[l] = libsumo::Lane::getEdgeID(layout.lanes[l].sumo_lane);
  }
  // Signal states per phase: each controlled link is green in the phase
  // that serves its incoming lane.
  const auto links = libsumo::TrafficLight::getControlledLinks(layout.tls_id);
  const int P = x.phases_per_cycle();
  std::vector<std::string> green(x.phases.size()), yellow(x.phases.size());
  const std::string all_red(links.size(), 'r');
  for (size_t ph = 0; ph < x.phases.size(); ++ph) {
    green[ph] = yellow[ph] = all_red;
    for (size_t k = 0; k < links.size(); ++k) {
      if (links[k].empty()) continue;
      auto it = lane_of_sumo.find(links[k][0].fromLane);
      if (it == lane_of_sumo.end()) continue;
      const auto& lanes = x.phases[ph].lanes;
      if (std::find(lanes.begin(), lanes.end(), it->second) != lanes.end()) {
        green[ph][k] = 'G';
        yellow[ph][k] = 'y';
      }
    }
  }

  {
    // The fixed plan as a static SUMO program, so that the plain `sumo`
    // binary can run the same day for comparison (BENCHMARKS.md).
    CoarseState none;
    none.flow_veh.assign(L, 0.0);
    const TimingPlan plan = fixed->NextPlan(none);
    OutputFile add(out_dir + "/fixed_plan.add.xml");
    add << "<additional>\n  <tlLogic id=\"" << layout.tls_id
        << "\" type=\"static\" programID=\"fixed\" offset=\"0\">\n";
    for (int p = 0; p < P; ++p) {
      const int ph = x.phase_orders[0].phases[p];
      add << "    <phase duration=\"" << plan.green_s[p] << "\" state=\""
          << green[ph] << "\"/>\n"
          << "    <phase duration=\"" << x.limits.yellow_s << "\" state=\""
          << yellow[ph] << "\"/>\n    <phase duration=\"" << x.limits.all_red_s
          << "\" state=\"" << all_red << "\"/>\n";
    }
    add << "  </tlLogic>\n</additional>\n";
    add.Commit();
  }
  // Written whole or not at all: a killed simulation leaves .partial names.
  OutputFile counts_file(out_dir + "/counts.csv"),
      flows_file(out_dir + "/flows.csv"), timing_file(out_dir + "/timing.csv"),
      truth_file(out_dir + "/truth_lane_cycles.csv"),
      truth_int_file(out_dir + "/truth_intervals.csv");
  std::ostream &counts = counts_file.stream(), &flows = flows_file.stream(),
               &timing = timing_file.stream(), &truth = truth_file.stream(),
               &truth_int = truth_int_file.stream();
  const std::string prov = "# d2tsc " + std::string(D2TSC_VERSION) +
                           " simulate: day " + std::to_string(o.day) +
                           ", seed " + std::to_string(o.seed) +
                           ", controller " + controller->name() + "\n";
  counts << prov << "# count_veh: vehicles whose front is within the last "
         << o.detection_range_m
         << " m before the stop line, sampled every 5 s\n"
         << "time_s,lane,count_veh\n";
  flows << prov
        << "# flow_veh: vehicles that crossed the lane's stop line in the "
           "interval\n"
        << "interval_start_s,lane,flow_veh\n";
  timing
      << prov
      << "# one row per cycle as run; greens by position in the phase order\n";
  {
    const std::vector<std::string> h = TimingHeader(P);
    for (size_t i = 0; i < h.size(); ++i) timing << (i ? "," : "") << h[i];
    timing << "\n";
  }
  WriteLaneCycleTruthHeader(truth, prov, o.queue_truth);
  truth_int
      << prov
      << "# per interval, signalized lanes: total delay (veh s), vehicles "
         "served,"
         " sum over lanes of the max queue (m)\n"
      << "interval_start_s,total_delay_veh_s,served_veh,sum_max_queue_m\n";

  ClosedLoopSummary summary;
  const double end_s = o.hours * 3600.0;
  const double yel = x.limits.yellow_s, ar = x.limits.all_red_s;
  // Controller clock.
  CycleTiming cycle;
  bool have_cycle = false;
  TimingPlan pending;
  bool have_pending = false;
  std::vector<double> red_start_next(L, INFINITY),
      green_start_next(L, INFINITY);
  std::vector<double> lane_red(L, 0.0);  // red of the open lane-cycle
  std::vector<LaneCycleTruth> open(L);
  // Interval accumulators.
  std::vector<double> flow_acc(L, 0.0), count_sum(L, 0.0), count_max(L, 0.0);
  int count_samples = 0;
  double int_delay = 0.0, int_served = 0.0;
  std::vector<double> int_queue(L, 0.0);
  std::unordered_map<std::string, int> on_lane, on_lane_next;
  std::vector<LaneSecond> lane_now(L);
  ObservedVehicles vehicles;
  PendingInsertions pending_insertions;
  std::string state;

  for (long t = static_cast<long>(o.begin_hours * 3600);
       t < static_cast<long>(end_s); ++t) {
    // 1. Controller: start a cycle when the last one ends.
    if (!have_cycle || t >= cycle.end_s()) {
      const int order = PhaseOrderAt(x, t);
      TimingPlan plan;
      if (have_pending) {
        plan = pending;
      } else {
        CoarseState none;
        none.phase_order = order;
        none.flow_veh.assign(L, 0.0);
        plan = fixed->NextPlan(none);
      }
      const bool had = have_cycle;
      cycle = CycleTiming{};
      cycle.start_s = static_cast<double>(t);
      cycle.cycle_s = plan.cycle_s;
      cycle.phase_order = order;
      cycle.green_s = plan.green_s;
      cycle.yellow_s = yel;
      cycle.all_red_s = ar;
      have_cycle = true;
      ++summary.cycles;
      timing << t << ',' << FormatNumber(cycle.cycle_s) << ','
             << x.phase_orders[order].id;
      for (double g : cycle.green_s) timing << ',' << FormatNumber(g);
      timing << ',' << FormatNumber(yel) << ',' << FormatNumber(ar) << '\n';
      for (int l = 0; l < L; ++l) {
        const auto p = x.GreenPosition(order, l);
        if (!p) continue;
        green_start_next[l] = cycle.GreenStart(*p);
        red_start_next[l] = green_start_next[l] + cycle.green_s[*p];
        (void)had;
      }
    }
    // 2. Signal state for [t, t+1).
    const double into = t - cycle.start_s;
    double edge = 0.0;
    const PhaseOrder& po = x.phase_orders[cycle.phase_order];
    std::string want = all_red;
    for (int p = 0; p < P; ++p) {
      const int ph = po.phases[p];
      if (into < edge + cycle.green_s[p]) {
        want = green[ph];
        break;
      }
      edge += cycle.green_s[p];
      if (into < edge + yel) {
        want = yellow[ph];
        break;
      }
      edge += yel;
      if (into < edge + ar) {
        want = all_red;
        break;
      }
      edge += ar;
    }
    if (want != state) {
      libsumo::TrafficLight::setRedYellowGreenState(layout.tls_id, want);
      state = want;
    }
    libsumo::Simulation::step();
    summary.departed += libsumo::Simulation::getDepartedNumber();
    const double now = static_cast<double>(t + 1);

    // 3. Lane-cycle boundaries: a lane's red starts when its green ends.
    for (int l = 0; l < L; ++l) {
      if (!x.lanes[l].signalized || now < red_start_next[l]) continue;
      LaneCycleTruth& c = open[l];
      if (c.start_s >= 0) {
        WriteLaneCycleTruthRow(truth, x.lanes[l].id, lane_red[l],
                               red_start_next[l] - c.start_s - lane_red[l], c);
        ++summary.lane_cycles;
      }
      c = LaneCycleTruth{};
      c.start_s = red_start_next[l];
      c.start_queue_m = lane_now[l].queue.length_m;  // the last second's
      c.start_vehicles = lane_now[l].vehicles;
      red_start_next[l] = INFINITY;  // set again when the next cycle starts
    }
    for (int l = 0; l < L; ++l)
      if (open[l].start_s >= 0 && std::isfinite(green_start_next[l]) &&
          green_start_next[l] > open[l].start_s)
        lane_red[l] = green_start_next[l] - open[l].start_s;

    // 4. Vehicle states on the incoming lanes.
    on_lane_next.clear();
    const bool sample = (t + 1) % 5 == 0;
    pending_insertions.Update();
    for (int l = 0; l < L; ++l) {
      lane_now[l] =
          observers[l].Observe(o.queue_truth, &vehicles, &on_lane_next);
      const LaneSecond& s = lane_now[l];
      if (sample) {
        counts << t + 1 << ',' << x.lanes[l].id << ',' << s.count_in_range
               << '\n';
        count_sum[l] += s.count_in_range;
        count_max[l] = std::max(count_max[l], s.count_in_range);
      }
      if (x.lanes[l].signalized) {
        LaneCycleTruth& c = open[l];
        c.AddSecond(
            s, pending_insertions.OnEdge(approach_edge[l]),
            c.start_s >= 0 && lane_red[l] > 0 && now >= c.start_s + lane_red[l],
            observers[l].length_m(), o.queue_truth.max_gap_m);
        int_delay += s.delay_veh_s;
        summary.total_delay_veh_s += s.delay_veh_s;
        int_queue[l] = std::max(int_queue[l], s.queue.length_m);
      }
    }
    count_samples += sample;
    // Vehicles gone from the incoming lanes crossed a stop line (teleports
    // are disabled, and no route ends on an incoming edge).
    for (const auto& [v, l] : on_lane)
      if (!on_lane_next.count(v)) {
        auto it = vehicles.find(v);
        flow_acc[l] += 1;
        ++summary.crossed;
        if (x.lanes[l].signalized) {
          open[l].AddServed(it->second);
          int_served += 1;
        }
        vehicles.erase(it);
      }
    std::swap(on_lane, on_lane_next);

    // 5. Interval end: write flows, ask the controller for the next plan.
    if (std::fmod(now, o.plan_interval_s) == 0.0) {
      const double start = now - o.plan_interval_s;
      double sum_q = 0.0;
      for (int l = 0; l < L; ++l) {
        flows << FormatNumber(start) << ',' << x.lanes[l].id << ','
              << flow_acc[l] << '\n';
        sum_q += int_queue[l];
      }
      summary.total_queue_m += sum_q;
      truth_int << FormatNumber(start) << ',' << FormatNumber(int_delay) << ','
                << int_served << ',' << FormatNumber(sum_q) << '\n';
      CoarseState s;
      s.time_s = now;
      s.interval_s = o.plan_interval_s;
      s.flow_veh = flow_acc;
      for (int l = 0; l < L; ++l) {
        s.mean_count_veh.push_back(count_samples ? count_sum[l] / count_samples
                                                 : 0.0);
        s.max_count_veh.push_back(count_max[l]);
      }
      s.phase_order = PhaseOrderAt(x, now);
      s.last_green_s = cycle.green_s;
      s.last_cycle_s = cycle.cycle_s;
      pending = controller->NextPlan(s);
      have_pending = true;
      std::fill(flow_acc.begin(), flow_acc.end(), 0.0);
      std::fill(count_sum.begin(), count_sum.end(), 0.0);
      std::fill(count_max.begin(), count_max.end(), 0.0);
      std::fill(int_queue.begin(), int_queue.end(), 0.0);
      count_samples = 0;
      int_delay = int_served = 0.0;
    }
  }
  summary.on_approach_at_end = static_cast<long>(on_lane.size());
  libsumo::Simulation::close();
  for (OutputFile* f :
       {&counts_file, &flows_file, &timing_file, &truth_file, &truth_int_file})
    f->Commit();
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0)
          .count();
  return summary;
}

}  // namespace d2tsc
