// d2tsc report: the self-contained HTML audit report.
#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>

#include "apps/commands.h"
#include "apps/program_options_util.h"
#include "estimation/io/input_error.h"
#include "estimation/report/audit_report.h"
#include "estimation/validation/validation.h"
#include "fd_calibration/calibration_report.h"

namespace po = boost::program_options;

namespace d2tsc {

int ReportCommand(const std::vector<std::string>& args) {
  AuditReportOptions o;
  ValidationOptions v;
  std::string estimates, truth, data, out, calibration;
  po::options_description all(
      "d2tsc report: write one self-contained HTML file (inline SVG, no "
      "scripts)\n"
      "with the validation tables, per-lane plots of estimate and truth over "
      "the\n"
      "day, detailed lane-cycles (counts, fitted xi_t band, N_cap, red/green) "
      "and\n"
      "the flagged lane-cycles\n\n"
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
      "also draw this many lane-cycles with the largest delay error")(
      "seed", po::value(&o.seed)->default_value(1),
      "seed of the infer run (redraws its posterior for the xi_t bands)")(
      "chains", po::value(&o.fit.sampler.chains)->default_value(4),
      "as in the infer run")(
      "iterations", po::value(&o.fit.sampler.iterations)->default_value(1000),
      "as in the infer run");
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
