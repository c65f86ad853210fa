// d2tsc evaluate: learned policies next to the conventional controllers in
// the SUMO closed loop, scored from ground truth.
#include <sys/wait.h>
#include <unistd.h>

#include <boost/program_options.hpp>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "apps/commands.h"
#include "apps/exit_codes.h"
#include "apps/program_options_util.h"
#include "estimation/inference/parallel_for.h"
#include "estimation/io/csv_reader.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "sumo/signal_controller.h"

namespace po = boost::program_options;

namespace d2tsc {

namespace {

std::string SelfPath() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "d2tsc";
  buf[n] = '\0';
  return buf;
}

struct Run {
  std::string controller;  // display name
  std::string args;        // --controller X or --policy DIR
  int day = 0;
  std::string dir;
  int exit_code = 0;
  double delay_veh_s = 0, queue_m = 0, served = 0;
};

}  // namespace

int EvaluateCommand(const std::vector<std::string>& args) {
  std::vector<std::string> policies, baselines;
  std::vector<int> days;
  std::string scenario, out_dir, plans, controller_options;
  double hours = 24.0, begin = 0.0;
  int jobs = 2;
  std::uint64_t seed = 1;
  po::options_description all(
      "d2tsc evaluate: run each learned policy and each conventional "
      "controller as\nthe controller of the SUMO closed loop on the given "
      "days (each run its own\nd2tsc simulate process) and report total delay "
      "and queue per day from ground\ntruth, with mean and sd over days\n\n"
      "usage: d2tsc evaluate --policy DIR [--policy DIR ...] --scenario DIR "
      "--days N [N ...] --out DIR");
  all.add_options()("help,h", "show this help")(
      "policy", po::value(&policies)->composing(),
      "checkpoint directory of d2tsc train (repeatable)")(
      "baseline",
      po::value(&baselines)
          ->multitoken()
          ->zero_tokens()
          ->default_value({"fixed", "balance"}, "fixed balance"),
      "conventional controllers to run next to the policies (none: "
      "--baseline alone): fixed, "
      "webster, balance, max-pressure, tod and max-pressure-tod (with "
      "--plans)")(
      "plans", po::value(&plans)->default_value(""),
      "plans.csv of the tod and max-pressure-tod baselines (d2tsc simulate "
      "--plans)")(
      "controller-options", po::value(&controller_options)->default_value(""),
      "more simulate options for every baseline, as one string (e.g. "
      "\"--saturation-flow 0.45 --startup-lost 2\")")(
      "scenario", po::value(&scenario)->required(),
      "directory made by d2tsc scenario")(
      "days", po::value(&days)->required()->multitoken(),
      "evaluation days (keep them out of the training days)")(
      "out", po::value(&out_dir)->required(),
      "output directory: one simulation per controller and day, "
      "evaluation.csv")("hours", DoubleValue(&hours, 24.0),
                        "end of each simulation, h after midnight")(
      "begin", DoubleValue(&begin, 0.0),
      "start of each simulation, h after midnight")(
      "seed", po::value(&seed)->default_value(1), "seed of demand and SUMO")(
      "jobs", po::value(&jobs)->default_value(2),
      "simulations run at once (libsumo: one per process)");
  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "evaluate", all, args, &vm,
          [&] {
            if (jobs < 1) throw OptionError("jobs", "must be at least 1");
            if (policies.empty() && baselines.empty())
              throw OptionError("policy", "give a policy or a baseline");
            for (const std::string& b : baselines)
              if (ControllerReadsPlans(b) && plans.empty())
                throw OptionError("plans",
                                  "the " + b + " baseline needs --plans");
          },
          &exit_code))
    return exit_code;
  std::vector<Run> runs;
  std::set<std::string> names;
  for (int day : days) {
    for (const std::string& p : policies) {
      // policy_<directory name>, without doubling a "policy_" prefix.
      std::filesystem::path path = std::filesystem::path(p).lexically_normal();
      if (path.filename().empty()) path = path.parent_path();  // "dir/"
      std::string dir_name = path.filename().string();
      if (dir_name.rfind("policy_", 0) == 0) dir_name.erase(0, 7);
      const std::string name = "policy_" + dir_name;
      if (day == days.front() && !names.insert(name).second) {
        std::cerr << "d2tsc evaluate: --policy: two policies are named " << name
                  << " (after their directories); rename one\n";
        return kExitUsage;
      }
      runs.push_back({name, "--policy " + p, day,
                      out_dir + "/" + name + "/day" + std::to_string(day)});
    }
    for (const std::string& b : baselines)
      runs.push_back(
          {b,
           "--controller " + b +
               (ControllerReadsPlans(b) ? " --plans " + plans : std::string()) +
               " " + controller_options,
           day, out_dir + "/" + b + "/day" + std::to_string(day)});
  }
  const std::string self = SelfPath();
  std::filesystem::create_directories(out_dir);
  ParallelFor(static_cast<int>(runs.size()), jobs, [&](int i) {
    Run& r = runs[i];
    std::ostringstream cmd;
    cmd << self << " simulate --scenario " << scenario << " --day " << r.day
        << " " << r.args << " --hours " << hours << " --begin " << begin
        << " --seed " << seed << " --out " << r.dir << " > " << r.dir
        << ".log 2>&1";
    std::filesystem::create_directories(
        std::filesystem::path(r.dir).parent_path());
    const int status = std::system(cmd.str().c_str());
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  });
  {
    int failed = 0;
    for (Run& r : runs) {
      if (r.exit_code != 0) {
        std::cerr << "d2tsc evaluate: " << r.controller << " day " << r.day
                  << " failed (exit " << r.exit_code << "), see " << r.dir
                  << ".log\n";
        ++failed;
        continue;
      }
      CsvReader csv(r.dir + "/truth_intervals.csv");
      const int d = csv.ColumnIndex("total_delay_veh_s");
      const int q = csv.ColumnIndex("sum_max_queue_m");
      const int s = csv.ColumnIndex("served_veh");
      while (csv.Next()) {
        r.delay_veh_s += csv.Number(d);
        r.queue_m += csv.Number(q);
        r.served += csv.Number(s);
      }
    }
    OutputFile out(out_dir + "/evaluation.csv");
    out << ProvenanceHeader("evaluate", EffectiveOptions(vm, {"help"}))
        << "# ground truth of each closed-loop run: total_delay_veh_s = sum "
           "of (1 - v/v_free) dt over signalized lanes; total_queue_m = sum "
           "over 5-min intervals of the lanes' max queues\n"
        << "controller,day,total_delay_veh_s,total_queue_m,served_veh,exit_"
           "code\n";
    std::map<std::string, std::vector<const Run*>> by;
    std::vector<std::string> order;
    for (const Run& r : runs) {
      out << r.controller << ',' << r.day << ',' << r.delay_veh_s << ','
          << r.queue_m << ',' << r.served << ',' << r.exit_code << '\n';
      if (!by.count(r.controller)) order.push_back(r.controller);
      if (r.exit_code == 0) by[r.controller].push_back(&r);
    }
    out.Commit();
    std::cout << std::left << std::setw(28) << "controller" << std::right
              << std::setw(6) << "days" << std::setw(16) << "delay veh s"
              << std::setw(12) << "sd" << std::setw(14) << "queue m"
              << std::setw(12) << "sd"
              << "\n";
    for (const std::string& name : order) {
      const auto& rs = by[name];
      auto stats = [&](double Run::*field, double* mean, double* sd) {
        double m = 0, v = 0;
        for (const Run* r : rs) m += r->*field;
        m = rs.empty() ? NAN : m / rs.size();
        for (const Run* r : rs) v += (r->*field - m) * (r->*field - m);
        *mean = m;
        *sd = rs.size() > 1 ? std::sqrt(v / (rs.size() - 1)) : NAN;
      };
      double dm, ds, qm, qs;
      stats(&Run::delay_veh_s, &dm, &ds);
      stats(&Run::queue_m, &qm, &qs);
      std::cout << std::left << std::setw(28) << name << std::right
                << std::setw(6) << rs.size() << std::fixed
                << std::setprecision(0) << std::setw(16) << dm << std::setw(12)
                << ds << std::setw(14) << qm << std::setw(12) << qs << "\n";
    }
    if (failed > 0) return 1;
  }
  return 0;
}

}  // namespace d2tsc
