#include "fd_calibration/calibration_report.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "estimation/io/csv_field.h"
#include "estimation/io/csv_reader.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "estimation/report/svg_plot.h"

namespace d2tsc {

namespace {

const std::vector<std::string> kColumns = {"lane",
                                           "detection_range_m",
                                           "cycles",
                                           "cap_cycles",
                                           "capacity_cycles",
                                           "free_samples",
                                           "jam_spacing_prior_m",
                                           "jam_spacing_m",
                                           "jam_spacing_fitted_m",
                                           "jam_spacing_sd_m",
                                           "jam_spacing_lo90_m",
                                           "jam_spacing_hi90_m",
                                           "jam_spacing_boot_bias_m",
                                           "jam_spacing_status",
                                           "starting_wave_time_prior_s",
                                           "starting_wave_time_s",
                                           "starting_wave_time_fitted_s",
                                           "starting_wave_time_sd_s",
                                           "starting_wave_time_lo90_s",
                                           "starting_wave_time_hi90_s",
                                           "starting_wave_time_boot_bias_s",
                                           "starting_wave_time_status",
                                           "free_speed_prior_m_s",
                                           "free_speed_m_s",
                                           "free_speed_fitted_m_s",
                                           "free_speed_sd_m_s",
                                           "free_speed_lo90_m_s",
                                           "free_speed_hi90_m_s",
                                           "free_speed_boot_bias_m_s",
                                           "free_speed_status",
                                           "prior_capacity_veh_h",
                                           "capacity_veh_h",
                                           "median_discharge_veh_h",
                                           "count_rmse_prior_veh",
                                           "count_rmse_veh",
                                           "objective_prior",
                                           "objective",
                                           "holdout_cycles",
                                           "holdout_count_rmse_prior_veh",
                                           "holdout_count_rmse_veh",
                                           "rounds",
                                           "converged",
                                           "last_move",
                                           "evaluations",
                                           "nlopt_result",
                                           "ceres_failures",
                                           "nlopt_failures",
                                           "note"};

std::string Num(double v) {
  if (!std::isfinite(v)) return "nan";
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

void WriteFdCalibrationCsv(const std::string& path, const std::string& header,
                           const FdCalibrationResult& result) {
  OutputFile file(path);
  std::ostream& out = file.stream();
  out << header << "# one row per signalized lane\n"
      << "# lane: lane id; detection_range_m: L_dr, m\n"
      << "# cycles, cap_cycles, capacity_cycles, free_samples: lane-cycles "
         "used; of which the modelled count reaches N_cap under the prior; "
         "of which in the capacity term under the calibrated FD; free-flow "
         "5-s samples under it\n";
  for (const char* p : {"jam_spacing", "starting_wave_time", "free_speed"}) {
    const std::string u = std::string(p) == "jam_spacing"  ? "_m (m/veh)"
                          : std::string(p) == "free_speed" ? "_m_s (m/s)"
                                                           : "_s (s)";
    const std::string n = p;
    out << "# " << n << "_prior" << u.substr(0, u.find(' ')) << ", " << n
        << u.substr(0, u.find(' ')) << ", " << n << "_fitted"
        << u.substr(0, u.find(' ')) << ": intersection.json's value, the "
        << "value to use (the prior unless identified), and what the fit gave "
           "(nan when not fitted) "
        << u.substr(u.find(' ') + 1) << "\n# " << n << "_sd"
        << u.substr(0, u.find(' ')) << ", " << n << "_lo90"
        << u.substr(0, u.find(' ')) << ", " << n << "_hi90"
        << u.substr(0, u.find(' ')) << ", " << n << "_boot_bias"
        << u.substr(0, u.find(' '))
        << ": bootstrap over cycles (thetas held): sd; 90% interval = its "
           "5-95% spread re-centred on the value (contains it); bias = "
           "bootstrap median - value (nan unless identified)\n# "
        << n
        << "_status: identified (calibrated), too_few_data, at_bound (the "
           "fit ran into a search bound), no_gain (the fit did not lower the "
           "prior's misfit) or not_identifiable (the interval spans most of "
           "the search range); all but identified keep the prior\n";
  }
  out << "# prior_capacity_veh_h, capacity_veh_h: u w k_j / (u + w) of the "
         "prior and calibrated FD, veh/h\n"
      << "# median_discharge_veh_h: median fitted discharge rate v_s of "
         "cycles that discharged at least min-discharge s, veh/h\n"
      << "# count_rmse_prior_veh, count_rmse_veh: RMSE of the 5-s counts with "
         "the thetas refit by the same Ceres fit under the prior and the "
         "calibrated FD, veh\n"
      << "# objective_prior, objective: the joint misfit (counts, capacity, "
         "free flow; lower is better) under each\n"
      << "# holdout_cycles, holdout_count_rmse_prior_veh, "
         "holdout_count_rmse_veh: the same count RMSE on the --holdout days' "
         "lane-cycles (0 and nan without them)\n"
      << "# rounds, converged, last_move: alternations of theta refit and FD "
         "fit run; 1 when the last one moved no parameter by more than the "
         "tolerance; the largest relative move in the last one\n"
      << "# evaluations, nlopt_result, ceres_failures, nlopt_failures: "
         "objective evaluations; NLopt's result of the last local fit; theta "
         "refits without a usable solution; NLopt runs that threw\n"
      << "# note: why a parameter kept its prior\n";
  for (size_t i = 0; i < kColumns.size(); ++i)
    out << (i ? "," : "") << kColumns[i];
  out << "\n";
  for (const LaneFdCalibration& r : result.lanes) {
    out << CsvField(r.lane) << "," << Num(r.detection_range_m) << ","
        << r.cycles << "," << r.cap_cycles << "," << r.capacity_cycles << ","
        << r.free_samples;
    for (const FdParameterEstimate* e :
         {&r.jam_spacing_m, &r.starting_wave_time_s, &r.free_speed_m_s})
      out << "," << Num(e->prior) << "," << Num(e->value) << ","
          << Num(e->fitted) << "," << Num(e->sd) << "," << Num(e->lo90) << ","
          << Num(e->hi90) << "," << Num(e->boot_bias) << ","
          << FdParameterStatusName(e->status);
    out << "," << Num(3600 * r.prior_capacity_veh_s) << ","
        << Num(3600 * r.capacity_veh_s) << "," << Num(3600 * r.median_v_s)
        << "," << Num(r.count_rmse_prior) << "," << Num(r.count_rmse) << ","
        << Num(r.objective_prior) << "," << Num(r.objective) << ","
        << r.holdout_cycles << "," << Num(r.holdout_count_rmse_prior) << ","
        << Num(r.holdout_count_rmse) << "," << r.rounds << ","
        << (r.converged ? 1 : 0) << "," << Num(r.last_move) << ","
        << r.evaluations << "," << CsvField(r.nlopt_result) << ","
        << r.ceres_failures << "," << r.nlopt_failures << ","
        << CsvField(r.note) << "\n";
  }
  file.Commit();
}

std::vector<LaneFdCalibration> ReadFdCalibrationCsv(const std::string& path) {
  CsvReader csv(path);
  csv.RequireHeader(kColumns);
  std::vector<LaneFdCalibration> lanes;
  while (csv.Next()) {
    LaneFdCalibration r;
    int i = 0;
    r.lane = csv.Text(i++);
    r.detection_range_m = csv.Number(i++);
    r.cycles = static_cast<int>(csv.Number(i++));
    r.cap_cycles = static_cast<int>(csv.Number(i++));
    r.capacity_cycles = static_cast<int>(csv.Number(i++));
    r.free_samples = static_cast<int>(csv.Number(i++));
    for (FdParameterEstimate* e :
         {&r.jam_spacing_m, &r.starting_wave_time_s, &r.free_speed_m_s}) {
      e->prior = csv.Number(i++);
      e->value = csv.Number(i++);
      e->fitted = csv.NumberOrNan(i++);
      e->sd = csv.NumberOrNan(i++);
      e->lo90 = csv.NumberOrNan(i++);
      e->hi90 = csv.NumberOrNan(i++);
      e->boot_bias = csv.NumberOrNan(i++);
      if (!ParseFdParameterStatus(csv.Text(i), &e->status))
        throw InputError(csv.path(), csv.line(), kColumns[i], csv.Text(i),
                         "not a status (identified, too_few_data, at_bound, "
                         "no_gain, not_identifiable)");
      ++i;
      e->calibrated = e->status == FdParameterStatus::kIdentified;
    }
    r.fd = {r.jam_spacing_m.value, r.starting_wave_time_s.value,
            r.free_speed_m_s.value};
    r.prior_capacity_veh_s = csv.NumberOrNan(i++) / 3600;
    r.capacity_veh_s = csv.NumberOrNan(i++) / 3600;
    r.median_v_s = csv.NumberOrNan(i++) / 3600;
    r.count_rmse_prior = csv.NumberOrNan(i++);
    r.count_rmse = csv.NumberOrNan(i++);
    r.objective_prior = csv.NumberOrNan(i++);
    r.objective = csv.NumberOrNan(i++);
    r.holdout_cycles = static_cast<int>(csv.Number(i++));
    r.holdout_count_rmse_prior = csv.NumberOrNan(i++);
    r.holdout_count_rmse = csv.NumberOrNan(i++);
    r.rounds = static_cast<int>(csv.Number(i++));
    r.converged = csv.Number(i++) != 0;
    r.last_move = csv.NumberOrNan(i++);
    r.evaluations = static_cast<int>(csv.Number(i++));
    r.nlopt_result = csv.Text(i++);
    r.ceres_failures = static_cast<int>(csv.Number(i++));
    r.nlopt_failures = static_cast<int>(csv.Number(i++));
    r.note = csv.Text(i++);
    lanes.push_back(r);
  }
  return lanes;
}

namespace {

const FdParameterEstimate& Parameter(const LaneFdCalibration& r, int p) {
  return p == 0   ? r.jam_spacing_m
         : p == 1 ? r.starting_wave_time_s
                  : r.free_speed_m_s;
}

// "1.2%" of a relative move.
std::string Percent(double v) { return HtmlNumber(100 * v, 2) + "%"; }

}  // namespace

std::string FdConvergenceText(const LaneFdCalibration& r) {
  if (r.rounds == 0) return "not fitted";
  const std::string rounds =
      std::to_string(r.rounds) + " round" + (r.rounds > 1 ? "s" : "");
  if (r.converged) return "converged in " + rounds;
  return rounds + ", not converged (last move " + Percent(r.last_move) + ")";
}

FdRecommendation RecommendFd(const LaneFdCalibration& r) {
  std::vector<int> identified;
  for (int p = 0; p < 3; ++p)
    if (Parameter(r, p).calibrated) identified.push_back(p);
  std::ostringstream o;
  if (identified.empty()) {
    o << "Keep the defaults. ";
    for (int p = 0; p < 3; ++p) {
      const FdParameterEstimate& e = Parameter(r, p);
      if (e.status == FdParameterStatus::kAtBound)
        o << "The " << FdParameterName(p) << " ran into its search bound ("
          << HtmlNumber(e.fitted, 2)
          << "): check the lane's detection range and speed limit before "
             "widening the bound. ";
      else if (e.status == FdParameterStatus::kNotIdentifiable)
        o << "The data allow almost any " << FdParameterName(p) << ". ";
    }
    if (r.jam_spacing_m.status == FdParameterStatus::kNoGain ||
        r.free_speed_m_s.status == FdParameterStatus::kNoGain)
      o << "The fitted FD did not fit the data better than the defaults. ";
    if (r.jam_spacing_m.status == FdParameterStatus::kTooFewData)
      o << "Jam spacing and t^S need days whose queues reach the end of the "
           "camera range ("
        << r.cap_cycles << " such cycles here). ";
    return {FdRecommendation::kKeepDefaults, o.str()};
  }
  const bool holdout = r.holdout_cycles > 0 &&
                       std::isfinite(r.holdout_count_rmse) &&
                       std::isfinite(r.holdout_count_rmse_prior);
  const double kSame = kFdHoldoutSameShare;
  if (FdWorseOnHoldout(r)) {
    o << "Do not use: on the held-out days the calibrated FD fits the counts "
         "worse than the defaults ("
      << HtmlNumber(r.holdout_count_rmse_prior, 3) << " &rarr; "
      << HtmlNumber(r.holdout_count_rmse, 3)
      << " veh RMSE); fd_lanes.json leaves the lane out.";
    return {FdRecommendation::kDoNotUse, o.str()};
  }
  std::string names;
  for (size_t i = 0; i < identified.size(); ++i)
    names +=
        std::string(i ? (i + 1 == identified.size() ? " and " : ", ") : "") +
        FdParameterName(identified[i]);
  if (holdout &&
      r.holdout_count_rmse >= (1 - kSame) * r.holdout_count_rmse_prior) {
    o << "Either: on the held-out days the calibrated " << names
      << " fit the counts as well as the defaults ("
      << HtmlNumber(r.holdout_count_rmse_prior, 3) << " &rarr; "
      << HtmlNumber(r.holdout_count_rmse, 3) << " veh RMSE).";
    return {FdRecommendation::kEither, o.str()};
  }
  o << "Use the calibrated " << names << " (fd_lanes.json): count RMSE "
    << HtmlNumber(r.count_rmse_prior, 3) << " &rarr; "
    << HtmlNumber(r.count_rmse, 3) << " veh on these days";
  if (holdout)
    o << ", " << HtmlNumber(r.holdout_count_rmse_prior, 3) << " &rarr; "
      << HtmlNumber(r.holdout_count_rmse, 3) << " veh on the held-out days.";
  else
    o << "; check it on a held-out day (--holdout) before relying on it.";
  if (!r.converged && r.rounds > 0)
    o << " Not converged: rerun with more --rounds to confirm.";
  return {FdRecommendation::kUse, o.str()};
}

std::string FdCalibrationSection(const std::vector<LaneFdCalibration>& lanes,
                                 const FdObservedPoints& points) {
  std::ostringstream o;
  int kinds[4] = {0, 0, 0, 0};
  for (const LaneFdCalibration& r : lanes) ++kinds[RecommendFd(r).kind];
  o << "<section id=\"fd_calibration\"><h2>Fundamental-diagram calibration</h2>"
    << "<p>Of " << lanes.size() << " lanes: <b>use the calibrated FD on "
    << kinds[FdRecommendation::kUse] << "</b>, either FD on "
    << kinds[FdRecommendation::kEither] << ", <b>do not use it on "
    << kinds[FdRecommendation::kDoNotUse] << "</b> (worse on held-out days), "
    << "keep the defaults on " << kinds[FdRecommendation::kKeepDefaults]
    << ". The calibration fits the FD of the paper's model (infer --model "
       "paper); with the default Newell model a calibrated FD made held-out "
       "SUMO days' 5-min delays worse (MAPE 3.5% &rarr; 21.9%, "
       "ACCURACY.md), so use fd_lanes.json with --model paper. Only an "
       "<i>identified</i> parameter is a "
       "calibration: one that ran into a search bound, did not lower the "
       "misfit, or whose interval spans most of the search range keeps its "
       "prior, with the fitted value shown for the record.</p>"
       "<p class=note>Value [90% interval] with the prior in grey; the "
       "interval is the bootstrap over cycles (the cycles' thetas held), its "
       "5&ndash;95% spread re-centred on the value. Count RMSE: the 5-s "
       "counts against the model with the thetas refit by the same Ceres "
       "fit under the prior and under the calibrated FD, on the calibration "
       "days and on the held-out days (--holdout). Convergence: the "
       "alternation "
       "of theta refits and FD fits stops when no parameter moves by more "
       "than 0.1% in a round; a lane that did not converge may still be "
       "trading its FD against its cycles' thetas.</p><table><tr>"
       "<th>lane</th><th>cycles</th><th>at N_cap</th><th>jam spacing, m</th>"
       "<th>t^S, s</th><th>free speed, m/s</th><th>capacity, veh/h</th>"
       "<th>count RMSE, veh</th><th>held out, veh</th>"
       "<th class=l>convergence</th><th class=l>recommendation</th></tr>";
  auto param = [](const FdParameterEstimate& e, int digits) {
    std::string s;
    if (e.calibrated) {
      s = "<b>" + HtmlNumber(e.value, digits) + "</b>";
      if (std::isfinite(e.lo90))
        s += " [" + HtmlNumber(e.lo90, digits) + ", " +
             HtmlNumber(e.hi90, digits) + "]";
    } else {
      s = HtmlNumber(e.value, digits) + " <i>" +
          FdParameterStatusName(e.status) + "</i>";
      if (std::isfinite(e.fitted))
        s += " (fit " + HtmlNumber(e.fitted, digits) + ")";
    }
    return s + " <span class=note>" + HtmlNumber(e.prior, digits) + "</span>";
  };
  for (const LaneFdCalibration& r : lanes) {
    o << "<tr><td class=l>" << HtmlEscape(r.lane) << "</td><td>" << r.cycles
      << "</td><td>" << r.cap_cycles << "</td><td>" << param(r.jam_spacing_m, 2)
      << "</td><td>" << param(r.starting_wave_time_s, 1) << "</td><td>"
      << param(r.free_speed_m_s, 1) << "</td><td>"
      << HtmlNumber(3600 * r.prior_capacity_veh_s, 0) << " &rarr; "
      << HtmlNumber(3600 * r.capacity_veh_s, 0) << "</td><td>"
      << HtmlNumber(r.count_rmse_prior, 3) << " &rarr; "
      << HtmlNumber(r.count_rmse, 3) << "</td><td>";
    if (r.holdout_cycles > 0)
      o << HtmlNumber(r.holdout_count_rmse_prior, 3) << " &rarr; "
        << HtmlNumber(r.holdout_count_rmse, 3);
    else
      o << "&ndash;";
    o << "</td><td class=l>" << HtmlEscape(FdConvergenceText(r))
      << "</td><td class=l>" << RecommendFd(r).html << "</td></tr>";
  }
  o << "</table><div class=row>";
  for (const LaneFdCalibration& r : lanes) {
    SvgPlot plot("Lane " + r.lane + ": fundamental diagram", "density, veh/km",
                 "flow, veh/h", 380, 240);
    const auto it = points.find(r.lane);
    if (it != points.end()) {
      std::vector<double> k, q;
      for (const FdObservedPoint& p : it->second) {
        k.push_back(p.density_veh_km);
        q.push_back(p.flow_veh_h);
      }
      plot.Points(k, q, "#888888", "cycles (green mean)", 1.2);
    }
    auto triangle = [&](const FundamentalDiagram& fd, double range_m,
                        const std::string& color, const std::string& label) {
      // Capacity point k_c = q_max / u; the starting wave w = L / t^S.
      const double kj = 1000.0 * fd.jam_density_veh_m();
      const double w = range_m / fd.starting_wave_time_s;
      const double q = 3600.0 * fd.free_speed_m_s * w * fd.jam_density_veh_m() /
                       (fd.free_speed_m_s + w);
      const double kc = q / (3.6 * fd.free_speed_m_s);
      plot.Line({0.0, kc, kj}, {0.0, q, 0.0}, color, label);
    };
    const FundamentalDiagram prior{r.jam_spacing_m.prior,
                                   r.starting_wave_time_s.prior,
                                   r.free_speed_m_s.prior};
    const double range_m = r.detection_range_m;
    triangle(prior, range_m, "#999999", "prior");
    triangle(r.fd, range_m, "#1f77b4", "calibrated");
    if (std::isfinite(r.median_v_s))
      plot.HLine(3600.0 * r.median_v_s, "#d62728", "median fitted v_s");
    o << plot.Render();
  }
  o << "</div><p class=note>Points: each lane-cycle's mean density in the "
       "range over its green against its stop-line flow over the green; "
       "saturated greens sit near the capacity, greens whose queue cleared "
       "below it.</p></section>";
  return o.str();
}

}  // namespace d2tsc
