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
#include "sumo/incoming_lanes.h"
#include "sumo/lane_cycle_truth.h"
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
  // The controllers drive one green per lane and one clearance per cycle.
  if (!x.uniform_clearance())
    throw InputError(scenario_dir + "/intersection.json", 0, "/phases", "",
                     "a phase has a yellow or all-red of its own; the closed "
                     "loop runs the timing limits' clearance after every "
                     "phase");
  for (size_t ord = 0; ord < x.phase_orders.size(); ++ord)
    for (size_t l = 0; l < x.lanes.size(); ++l)
      if (x.GreenPositions(static_cast<int>(ord), static_cast<int>(l)).size() >
          1)
        throw InputError(scenario_dir + "/intersection.json", 0,
                         "/phase_orders", x.phase_orders[ord].id,
                         "lane '" + x.lanes[l].id +
                             "' is green in more than one phase; the closed "
                             "loop drives one green per lane and cycle");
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
  for (int l = 0; l < L; ++l) lane_of_sumo[layout.lanes[l].sumo_lane] = l;
  IncomingLanes lanes(x, layout.lanes,
                      std::vector<double>(L, o.detection_range_m),
                      o.queue_truth);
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
  RecordingFiles files(out_dir);
  std::ostream &counts = files.counts.stream(), &flows = files.flows.stream(),
               &timing = files.timing.stream(), &truth = files.truth.stream(),
               &truth_int = files.truth_intervals.stream();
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
  std::vector<bool> in_green(L, false);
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
      summary.lane_cycles +=
          lanes.StartLaneCycle(l, red_start_next[l], lane_red[l], truth);
      red_start_next[l] = INFINITY;  // set again when the next cycle starts
    }
    for (int l = 0; l < L; ++l) {
      const double start = lanes.open_start_s(l);
      if (start >= 0 && std::isfinite(green_start_next[l]) &&
          green_start_next[l] > start)
        lane_red[l] = green_start_next[l] - start;
      in_green[l] = start >= 0 && lane_red[l] > 0 && now >= start + lane_red[l];
    }

    // 4. Vehicle states on the incoming lanes.
    lanes.Observe(now, (t + 1) % 5 == 0, in_green, counts);

    // 5. Interval end: write flows, ask the controller for the next plan.
    if (std::fmod(now, o.plan_interval_s) == 0.0) {
      const IncomingInterval interval = lanes.EndInterval(
          now - o.plan_interval_s, /*write=*/true, flows, truth_int);
      summary.total_queue_m += interval.sum_max_queue_m;
      CoarseState s;
      s.time_s = now;
      s.interval_s = o.plan_interval_s;
      s.flow_veh = interval.flow_veh;
      s.mean_count_veh = interval.mean_count_veh;
      s.max_count_veh = interval.max_count_veh;
      s.phase_order = PhaseOrderAt(x, now);
      s.last_green_s = cycle.green_s;
      s.last_cycle_s = cycle.cycle_s;
      pending = controller->NextPlan(s);
      have_pending = true;
    }
  }
  summary.crossed = lanes.crossed();
  summary.total_delay_veh_s = lanes.total_delay_veh_s();
  summary.on_approach_at_end = lanes.vehicles_on_lanes();
  libsumo::Simulation::close();
  files.Commit();
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0)
          .count();
  return summary;
}

}  // namespace d2tsc
