// d2tsc scenario and d2tsc simulate: the SUMO bridge on the command line.
#include <libsumo/libsumo.h>

#include <boost/program_options.hpp>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "apps/commands.h"
#include "apps/exit_codes.h"
#include "apps/program_options_util.h"
#include "estimation/io/csv_field.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "estimation/io/run_record.h"
#ifdef D2TSC_WITH_TORCH
#include "rl/policy_controller.h"
#endif
#include "sumo/closed_loop.h"
#include "sumo/net_intersection.h"
#include "sumo/scenario.h"

namespace po = boost::program_options;

namespace d2tsc {

namespace {

// scenario --net: intersection.json for one traffic light of the user's net.
int DescribeNet(const NetIntersectionOptions& o, const std::string& out_dir) {
  const NetIntersection n = DescribeTrafficLight(o);
  PrepareOutputDirectory(out_dir);
  {
    OutputFile json(out_dir + "/intersection.json");
    json << IntersectionToJson(n.intersection);
    json.Commit();
    OutputFile lanes(out_dir + "/sumo_lanes.csv");
    lanes << "# d2tsc " D2TSC_VERSION " scenario: " << o.net_path
          << ", traffic light " << o.tls_id << "\n"
          << "# lane: the estimator's lane id in intersection.json\n"
          << "# sumo_lane: the SUMO lane it stands for\n"
          << "lane,sumo_lane\n";
    for (const SumoLane& l : n.layout.lanes)
      lanes << CsvField(l.lane_id) << ',' << CsvField(l.sumo_lane) << '\n';
    lanes.Commit();
  }
  std::cout << "d2tsc scenario: traffic light " << o.tls_id << " of "
            << o.net_path << ": " << n.summary.ToString() << "\nwrote "
            << out_dir << "/intersection.json, " << out_dir
            << "/sumo_lanes.csv\n";
  return 0;
}

// scenario --net --tls all: every traffic light of the net, each described
// one in DIR/<id>/, and traffic_lights.csv saying what became of each.
int DescribeEveryLight(const NetIntersectionOptions& o,
                       const std::string& out_dir) {
  const std::vector<NetTrafficLight> lights = DescribeEveryTrafficLight(o);
  PrepareOutputDirectory(out_dir);
  OutputFile table(out_dir + "/traffic_lights.csv");
  table << "# d2tsc " D2TSC_VERSION " scenario: every traffic light of "
        << o.net_path << "\n"
        << "# tls: traffic-light id; dir: its intersection.json's directory "
           "(empty when not described)\n"
        << "# incoming_lanes, described_lanes, signalized, green_phases, "
           "cycle_s: of the description\n"
        << "# problems: what it could not describe or approximated; error: "
           "why there is no description\n"
        << "tls,dir,incoming_lanes,described_lanes,signalized,green_phases,"
           "cycle_s,problems,error\n";
  int described = 0, with_problems = 0;
  for (const NetTrafficLight& t : lights) {
    std::string dir;
    if (t.described) {
      dir = t.tls_id;
      for (char& c : dir)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' &&
            c != '-' && c != '.')
          c = '_';
      std::filesystem::create_directories(out_dir + "/" + dir);
      OutputFile json(out_dir + "/" + dir + "/intersection.json");
      json << IntersectionToJson(t.result.intersection);
      json.Commit();
      ++described;
      with_problems += !t.result.summary.problems.empty();
    }
    const NetIntersectionSummary& s = t.result.summary;
    std::string problems;
    for (const std::string& p : s.problems)
      problems += (problems.empty() ? "" : " | ") + p;
    table << CsvField(t.tls_id) << ',' << CsvField(dir) << ','
          << s.incoming_lanes << ',' << s.described << ',' << s.signalized
          << ',' << s.green_phases << ',' << s.cycle_s << ','
          << CsvField(problems) << ',' << CsvField(t.error) << '\n';
  }
  table.Commit();
  std::cout << "d2tsc scenario: " << lights.size() << " traffic lights of "
            << o.net_path << ": " << described << " described ("
            << with_problems << " with something not described), "
            << lights.size() - described << " not; each one's outcome in "
            << out_dir << "/traffic_lights.csv\n";
  return 0;
}

}  // namespace

int ScenarioCommand(const std::vector<std::string>& args) {
  ScenarioOptions o;
  NetIntersectionOptions net;
  std::string out_dir;
  po::options_description all(
      "d2tsc scenario: build the SUMO network of the 4-arm, 17-lane, 4-phase\n"
      "intersection with netconvert from plain XML, and its "
      "intersection.json;\nor, with --net and --tls, describe one traffic "
      "light of your own SUMO\nnetwork as intersection.json (saying what "
      "the format cannot describe)\n\n"
      "usage: d2tsc scenario --out DIR [options]\n"
      "       d2tsc scenario --net NET.xml --tls ID --out DIR [options]");
  all.add_options()("help,h", "show this help")(
      "out", po::value(&out_dir)->required(), "scenario directory (created)")(
      "approach-length", DoubleValue(&o.approach_length_m, 500.0),
      "length of each approach, m (>= 450 so queues can exceed the 150 m "
      "range)")("speed-limit", DoubleValue(&o.speed_limit_m_s, 13.89),
                "speed limit, m/s")(
      "net", po::value(&net.net_path)->default_value(""),
      "a SUMO network (.net.xml) to describe instead of building the test "
      "intersection")(
      "tls", po::value(&net.tls_id)->default_value(""),
      "with --net: the traffic light's id, or all: every one, each in "
      "DIR/<id>/ with DIR/traffic_lights.csv saying what became of each")(
      "program", po::value(&net.program_id)->default_value(""),
      "with --net: its signal program (default: the one the net starts "
      "with)")("detection-range", DoubleValue(&net.detection_range_m, 150.0),
               "with --net: the camera range, m (capped at each lane's "
               "length)");
  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "scenario", all, args, &vm,
          [&] {
            o.Validate();
            if (!net.net_path.empty() || !net.tls_id.empty()) net.Validate();
          },
          &exit_code))
    return exit_code;
  if (!net.net_path.empty())
    return net.tls_id == "all" ? DescribeEveryLight(net, out_dir)
                               : DescribeNet(net, out_dir);
  try {
    BuildScenario(o, out_dir);
  } catch (const std::runtime_error& e) {  // netconvert failed
    std::cerr << "d2tsc scenario: " << e.what() << "\n";
    return kExitOsError;
  }
  std::cout << "d2tsc scenario: " << out_dir << "/net.net.xml, " << out_dir
            << "/intersection.json\n";
  return 0;
}

int SimulateCommand(const std::vector<std::string>& args) {
  ClosedLoopOptions o;
  std::string scenario, out_dir, policy, plans;
  po::options_description all(
      "d2tsc simulate: run one day of the SUMO scenario in closed loop "
      "(libsumo,\n"
      "in process) and write counts.csv, flows.csv, timing.csv (what d2tsc "
      "infer\n"
      "reads), truth_lane_cycles.csv and truth_intervals.csv\n\n"
      "usage: d2tsc simulate --scenario DIR --day N --controller "
      "fixed|webster|balance|max-pressure|tod|max-pressure-tod --out DIR "
      "[options]\n"
      "       d2tsc simulate --scenario DIR --day N --policy DIR --out DIR");
  all.add_options()("help,h", "show this help")(
      "scenario", po::value(&scenario)->required(),
      "directory made by d2tsc scenario")("day", po::value(&o.day)->required(),
                                          "day number: days differ in demand")(
      "controller", po::value(&o.controller)->default_value("balance"),
      "fixed | webster | balance | max-pressure (cyclic, Le et al. 2015, at "
      "--fixed-cycle) | tod (the plan table of --plans) | max-pressure-tod "
      "(max-pressure on the cycles of --plans)")(
      "plans", po::value(&plans)->default_value(""),
      "tod, max-pressure-tod: plans.csv, begin_h,cycle_s and a green weight "
      "per phase id, a row per period of the day")(
      "policy", po::value(&policy)->default_value(""),
      "checkpoint directory of d2tsc train: the learned policy controls "
      "instead of --controller")("out", po::value(&out_dir)->required(),
                                 "output directory (created)")(
      "hours", DoubleValue(&o.hours, 24.0),
      "end of the simulation, h after midnight")(
      "begin", DoubleValue(&o.begin_hours, 0.0),
      "start of the simulation, h after midnight (on a 5-min boundary)")(
      "seed", po::value(&o.seed)->default_value(1), "seed of demand and SUMO")(
      "demand-scale", DoubleValue(&o.demand_scale, 1.0),
      "multiplies every flow")(
      "demand-noise", DoubleValue(&o.demand_noise, 0.1),
      "day-to-day log-normal sd of each route-hour flow")(
      "fixed-cycle", DoubleValue(&o.controller_options.fixed_cycle_s, 120.0),
      "cycle of the fixed plan and of max-pressure, s")(
      "target-saturation",
      DoubleValue(&o.controller_options.target_saturation, 0.9),
      "balance controller: target degree of saturation")(
      "max-cycle-step",
      DoubleValue(&o.controller_options.max_cycle_step_s, 10.0),
      "balance controller: largest cycle change per plan, s")(
      "max-cycle", DoubleValue(&o.controller_options.max_cycle_s, 0.0),
      "webster, balance: the site's longest cycle, s (0: the "
      "intersection's limit)")(
      "saturation-flow",
      DoubleValue(&o.controller_options.saturation_flow_veh_s, 0.5),
      "webster, balance, max-pressure: saturation flow per lane, veh/s of "
      "green")("startup-lost",
               DoubleValue(&o.controller_options.startup_lost_s, 0.0),
               "webster: start-up lost time per phase, s (added to the "
               "clearances in L)");
  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "simulate", all, args, &vm,
          [&] {
            const bool table = ControllerReadsPlans(o.controller);
            if (table && plans.empty())
              throw OptionError(
                  "plans", "the " + o.controller + " controller needs --plans");
            if (!table && !plans.empty())
              throw OptionError("plans",
                                "only the tod and max-pressure-tod "
                                "controllers read it");
            o.Validate();
          },
          &exit_code))
    return exit_code;
  try {
    const std::vector<std::string> effective = EffectiveOptions(vm, {"help"});
    RunRecord run(
        "simulate", out_dir, effective,
        {"routes.rou.xml", "intersection.json", "counts.csv", "flows.csv",
         "timing.csv", "truth_lane_cycles.csv", "truth_intervals.csv",
         "fixed_plan.add.xml", "policy_decisions.csv"});
    run.AddInput(scenario + "/net.net.xml");
    run.AddInput(scenario + "/intersection.json");
    if (!plans.empty()) {
      run.AddInput(plans);
      o.controller_options.time_of_day_plans = ReadTimeOfDayPlans(
          plans, ReadIntersection(scenario + "/intersection.json"));
    }
    std::unique_ptr<SignalController> learned;
    if (!policy.empty()) {
#ifdef D2TSC_WITH_TORCH
      learned = MakePolicyController(
          policy, ReadIntersection(scenario + "/intersection.json"),
          out_dir + "/policy_decisions.csv");
#else
      // d2tsc hands --policy to d2tsc-torch before it gets here.
      throw std::logic_error("simulate --policy without LibTorch");
#endif
    }
    const std::string name = learned ? learned->name() : o.controller;
    const ClosedLoopSummary s =
        RunClosedLoop(scenario, out_dir, o, std::move(learned));
    run.Finish();
    std::cout << "d2tsc simulate: day " << o.day << " " << name << ": departed "
              << s.departed << ", crossed " << s.crossed
              << ", on approaches at end " << s.on_approach_at_end
              << ", cycles " << s.cycles << ", lane-cycles " << s.lane_cycles
              << ", total delay " << s.total_delay_veh_s
              << " veh s, total queue " << s.total_queue_m << " m, "
              << s.seconds << " s -> " << out_dir << "\n";
  } catch (const libsumo::TraCIException& e) {
    std::cerr << "d2tsc simulate: SUMO: " << e.what() << "\n";
    return kExitDataError;
  }
  return 0;
}

}  // namespace d2tsc
