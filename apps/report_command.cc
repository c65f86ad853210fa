// d2tsc report: the self-contained HTML audit report.
#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>
#include <map>

#include "apps/commands.h"
#include "apps/program_options_util.h"
#include "estimation/io/input_error.h"
#include "estimation/io/intersection.h"
#include "estimation/io/run_record.h"
#include "estimation/report/audit_report.h"
#include "estimation/validation/validation.h"
#include "fd_calibration/calibration_report.h"
#include "fd_calibration/fd_lanes_file.h"

namespace po = boost::program_options;

namespace d2tsc {
namespace {

// The lanes as the infer run in `estimates` fitted them: `data_dir`'s
// intersection.json with the run's --fd file and FD overrides (from its
// run.json). Estimates the report cannot honour are refused (InputError):
// no complete run.json, a model it does not know, an FD file it cannot
// read.
Intersection FittedLanes(const std::string& estimates,
                         const std::string& data_dir) {
  const RecordedRun run = ReadRecordedRun(estimates, "infer");
  std::map<std::string, std::string> option;
  for (const std::string& o : run.options) {
    const size_t space = o.find(' ');
    option[o.substr(
        2, space == std::string::npos ? std::string::npos : space - 2)] =
        space == std::string::npos ? "" : o.substr(space + 1);
  }
  const std::string record = estimates + "/" + RunRecord::kFileName;
  const std::string model = option.count("model") ? option["model"] : "";
  if (model != "newell" && model != "paper")
    throw InputError(record, 0, "--model", model,
                     "the report draws the newell and paper models only");
  Intersection x = ReadIntersection(data_dir + "/intersection.json");
  if (!option["fd"].empty()) {
    if (!std::filesystem::exists(option["fd"]))
      throw InputError(record, 0, "--fd", option["fd"],
                       "the estimates were fitted with this FD file, which "
                       "cannot be found from here (run the report from where "
                       "infer ran)");
    ApplyFdLanesJson(option["fd"], &x);
  }
  const double jam = option.count("jam-spacing")
                         ? std::stod(option["jam-spacing"])
                         : 0.0,
               wave = option.count("starting-wave-time")
                          ? std::stod(option["starting-wave-time"])
                          : 0.0;
  for (Lane& lane : x.lanes) {
    if (jam > 0) lane.fd.jam_spacing_m = jam;
    if (wave > 0) lane.fd.starting_wave_time_s = wave;
  }
  return x;
}

}  // namespace

int ReportCommand(const std::vector<std::string>& args) {
  AuditReportOptions o;
  ValidationOptions v;
  std::string estimates, truth, data, out, calibration;
  po::options_description all(
      "d2tsc report: write one self-contained HTML file (inline SVG, no "
      "scripts)\n"
      "with the validation tables, per-lane plots of estimate and truth over "
      "the\n"
      "day, detailed lane-cycles (counts, fitted xi_t, N_cap, red/green) and\n"
      "the flagged lane-cycles; everything from the stored estimates (their\n"
      "run.json gives the FD the run used), nothing re-sampled\n\n"
      "usage: d2tsc report --estimates DIR (--truth DIR | --data DIR) --out "
      "FILE.html [options]");
  all.add_options()("help,h", "show this help")(
      "estimates", po::value(&estimates)->required(),
      "output directory of d2tsc infer")(
      "truth", po::value(&truth),
      "output directory of d2tsc simulate: adds accuracy, coverage and the "
      "estimate-against-truth plots")(
      "data", po::value(&data),
      "without --truth (field data): the directory of the infer inputs "
      "(intersection.json, counts.csv); the report then audits the "
      "estimates from their own diagnostics")(
      "out", po::value(&out)->required(), "HTML file to write")(
      "calibration", po::value(&calibration)->default_value(""),
      "output directory of d2tsc calibrate: adds the FD calibration section")(
      "cycle", po::value(&o.cycles)->composing(),
      "a lane-cycle to draw in detail, LANE@START_S (repeatable)")(
      "worst", po::value(&o.worst_cycles)->default_value(8),
      "also draw this many lane-cycles with the largest delay error");
  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "report", all, args, &vm,
          [&] {
            if (truth.empty() == data.empty())
              throw OptionError("truth",
                                "give --truth (simulated days) or "
                                "--data (field data), not both");
            o.Validate();
          },
          &exit_code))
    return exit_code;
  {
    ValidationRun run{estimates, truth.empty() ? data : truth, ""};
    o.intersection = FittedLanes(estimates, run.truth_dir);
    if (std::filesystem::exists(estimates + "/performance.csv"))
      o.performance_csv = estimates + "/performance.csv";
    run.has_truth = !truth.empty();
    const ValidationResult r = ValidateEstimates({run}, v);
    if (!calibration.empty())
      o.extra_sections.push_back(FdCalibrationSection(
          ReadFdCalibrationCsv(calibration + "/fd_calibration.csv"),
          ReadFdPointsCsv(calibration + "/fd_points.csv")));
    const std::filesystem::path p(out);
    if (p.has_parent_path())
      std::filesystem::create_directories(p.parent_path());
    WriteAuditReport(out, r, run.truth_dir, o);
    std::cout << "d2tsc report: " << out << "\n";
  }
  return 0;
}

}  // namespace d2tsc
