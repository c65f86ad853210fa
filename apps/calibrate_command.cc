// d2tsc calibrate: per-lane fundamental-diagram calibration with NLopt.
#include <boost/program_options.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "apps/commands.h"
#include "apps/detector_inputs.h"
#include "apps/program_options_util.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "estimation/io/run_record.h"
#include "estimation/report/audit_report.h"
#include "estimation/report/svg_plot.h"
#include "fd_calibration/calibration_report.h"
#include "fd_calibration/estimated_thetas.h"
#include "fd_calibration/fd_calibration.h"
#include "fd_calibration/fd_lanes_file.h"

namespace po = boost::program_options;

namespace d2tsc {

int CalibrateCommand(const std::vector<std::string>& args) {
  FdCalibrationOptions o;
  DetectorInputs in;
  std::string estimates, out_dir;
  std::vector<std::string> holdouts;
  po::options_description io = in.InputOptions();
  io.add_options()("estimates", po::value(&estimates)->default_value(""),
                   "output directory of a d2tsc infer run on the same data: "
                   "its posterior means start the thetas (default: a Ceres "
                   "fit under the prior FD)")(
      "holdout", po::value(&holdouts)->composing(),
      "a held-out day of the same intersection, a directory with counts.csv, "
      "flows.csv and timing.csv (repeatable): the count fit under the prior "
      "and the calibrated FD there, the check before using fd_lanes.json")(
      "out", po::value(&out_dir)->required(),
      "output directory (created): fd_lanes.json, fd_calibration.csv, "
      "fd_points.csv, calibration.html, rejects.csv");
  po::options_description fit("Calibration");
  fit.add_options()("rounds", po::value(&o.rounds)->default_value(3),
                    "alternations of theta refit and FD fit")(
      "bootstrap", po::value(&o.bootstrap)->default_value(100),
      "bootstrap resamples of each lane's cycles (0 = no uncertainty)")(
      "seed", po::value(&o.seed)->default_value(1), "bootstrap seed")(
      "threads", po::value(&o.threads)->default_value(0),
      "worker threads over lanes (0 = all cores); results do not depend on "
      "it")("global-evaluations",
            po::value(&o.global_evaluations)->default_value(300),
            "NLopt DIRECT-L evaluations per FD fit (first round)")(
      "local-evaluations", po::value(&o.local_evaluations)->default_value(300),
      "NLopt BOBYQA evaluations per FD fit")(
      "capacity-sd", DoubleValue(&o.objective.capacity_sd_veh_s, 0.05),
      "spread of a cycle's v_s around the triangular capacity, veh/s")(
      "min-discharge", DoubleValue(&o.objective.min_discharge_s, 10.0),
      "a cycle's v_s counts towards capacity when its queue discharged this "
      "long, s")("free-flow-sd",
                 DoubleValue(&o.objective.free_flow_sd_veh, 1.0),
                 "sd of a free-flow count around v_n L_dr / u, veh")(
      "free-flow-margin", DoubleValue(&o.objective.free_flow_margin_s, 10.0),
      "free-flow samples start this long after the fitted queue cleared, s")(
      "min-cap-cycles", po::value(&o.min_cap_cycles)->default_value(10),
      "fit jam spacing and t^S only with this many cycles reaching N_cap")(
      "min-free-samples", po::value(&o.min_free_samples)->default_value(30),
      "fit the free speed only with this many free-flow samples")(
      "jam-spacing-min", DoubleValue(&o.jam_spacing_min_m, 5.5),
      "search bound, m")("jam-spacing-max",
                         DoubleValue(&o.jam_spacing_max_m, 12.0),
                         "search bound, m")(
      "wave-speed-min", DoubleValue(&o.wave_speed_min_m_s, 2.5),
      "search bound of the starting-wave speed L_dr / t^S, m/s")(
      "wave-speed-max", DoubleValue(&o.wave_speed_max_m_s, 10.0),
      "search bound, m/s")("free-speed-min",
                           DoubleValue(&o.free_speed_min_m_s, 5.0),
                           "search bound, m/s")(
      "free-speed-max", DoubleValue(&o.free_speed_max_m_s, 25.0),
      "search bound, m/s")("gp-h0", DoubleValue(&o.gp.h0, 0.5),
                           "GP kernel variance h_0, veh^2 (as in infer)")(
      "gp-eta", DoubleValue(&o.gp.eta, 1.0), "GP white-noise sd eta, veh")(
      "gp-length-scale", DoubleValue(&o.gp.length_scale_s, 10.0),
      "GP length scale lambda, s")(
      "min-samples", po::value(&o.fit.min_samples)->default_value(6),
      "lane-cycles with fewer 5-s samples are left out");
  po::options_description all(
      "d2tsc calibrate: calibrate each lane's triangular fundamental diagram "
      "(jam\nspacing, starting-wave time t^S, free speed) from the coarse "
      "data\n\nusage: d2tsc calibrate --intersection F --counts F --flows F "
      "--timing F\n       [--estimates DIR] --out DIR [options]");
  all.add_options()("help,h", "show this help");
  all.add(io).add(fit).add(in.CheckOptions());
  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "calibrate", all, args, &vm,
          [&] {
            o.Validate();
            in.log.Validate();
          },
          &exit_code))
    return exit_code;
  {
    const std::vector<std::string> effective = EffectiveOptions(vm, {"help"});
    const std::string header = ProvenanceHeader("calibrate", effective);
    RunRecord run("calibrate", out_dir, effective,
                  {"fd_lanes.json", "fd_calibration.csv", "fd_points.csv",
                   "rejects.csv", "calibration.html"});
    for (const std::string& p : in.Paths()) run.AddInput(p);
    std::vector<DetectorInputs> held_out;
    for (const std::string& dir : holdouts) {
      DetectorInputs h = in;
      h.counts = dir + "/counts.csv";
      h.flows = dir + "/flows.csv";
      h.timing = dir + "/timing.csv";
      for (const std::string& p : {h.counts, h.flows, h.timing})
        run.AddInput(p);
      held_out.push_back(h);
    }
    if (!estimates.empty()) run.AddInput(estimates + "/lane_cycles.csv");
    const LoadedDetectorData d = LoadDetectorData(in);
    std::vector<std::optional<Theta>> start;
    int matched = 0;
    if (!estimates.empty())
      start = ReadEstimatedThetas(estimates + "/lane_cycles.csv",
                                  d.intersection, d.cycles, &matched);
    FdCalibrationResult r = CalibrateFundamentalDiagrams(
        d.intersection, d.cycles, o, estimates.empty() ? nullptr : &start);
    if (!held_out.empty()) {
      std::vector<LaneCycle> cycles;
      for (const DetectorInputs& h : held_out) {
        // Each day's cycles indexed by the same lanes; a day's rejects are
        // counted in its own summary line.
        const LoadedDetectorData day = LoadDetectorData(h);
        std::cerr << h.counts << ": held out, " << day.RowsLine() << "\n";
        cycles.insert(cycles.end(), day.cycles.begin(), day.cycles.end());
      }
      EvaluateFdOnHoldout(d.intersection, cycles, o, &r);
    }
    const FdObservedPoints points = ObservedFdPoints(d.intersection, d.cycles);
    WriteFdLanesJson(out_dir + "/fd_lanes.json", header, r);
    WriteFdCalibrationCsv(out_dir + "/fd_calibration.csv", header, r);
    WriteFdPointsCsv(out_dir + "/fd_points.csv", header, points);
    d.rejects.WriteCsv(out_dir + "/rejects.csv", header);
    {
      OutputFile html(out_dir + "/calibration.html");
      std::string sources = "calibrated on " + HtmlEscape(in.counts);
      for (const DetectorInputs& h : held_out)
        sources += "; held out: " + HtmlEscape(h.counts);
      html << HtmlReportPage("D2TSC FD calibration",
                             "<h1>D2TSC calibration report</h1><p "
                             "class=note>d2tsc " D2TSC_VERSION "; " +
                                 sources + "</p>" +
                                 FdCalibrationSection(r.lanes, points));
      html.Commit();
    }
    run.Finish();
    std::cerr << d.read.ToString();
    std::cout << "d2tsc calibrate: " << d.RowsLine() << "; lane-cycles "
              << d.cycles.size();
    if (!estimates.empty()) std::cout << " (" << matched << " from estimates)";
    std::cout << "; " << r.summary.ToString() << "; out " << out_dir << "\n";
  }
  return 0;
}

}  // namespace d2tsc
