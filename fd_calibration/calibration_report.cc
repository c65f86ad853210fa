#include "fd_calibration/calibration_report.h"

#include <cmath>
#include <fstream>
#include <sstream>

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
                                           "jam_spacing_sd",
                                           "jam_spacing_q05",
                                           "jam_spacing_q95",
                                           "jam_spacing_calibrated",
                                           "starting_wave_time_prior_s",
                                           "starting_wave_time_s",
                                           "starting_wave_time_sd",
                                           "starting_wave_time_q05",
                                           "starting_wave_time_q95",
                                           "starting_wave_time_calibrated",
                                           "free_speed_prior_m_s",
                                           "free_speed_m_s",
                                           "free_speed_sd",
                                           "free_speed_q05",
                                           "free_speed_q95",
                                           "free_speed_calibrated",
                                           "prior_capacity_veh_s",
                                           "capacity_veh_s",
                                           "median_v_s",
                                           "count_rmse_prior_veh",
                                           "count_rmse_veh",
                                           "objective_prior",
                                           "objective",
                                           "rounds",
                                           "converged",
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

std::string F(double v, int digits) {
  if (!std::isfinite(v)) return "&ndash;";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

// No commas inside a field: the toolkit's CSVs are unquoted.
std::string Field(std::string s) {
  for (char& c : s)
    if (c == ',' || c == '\n') c = ';';
  return s;
}

}  // namespace

void WriteFdCalibrationCsv(const std::string& path, const std::string& header,
                           const FdCalibrationResult& result) {
  OutputFile file(path);
  std::ostream& out = file.stream();
  out << header
      << "# jam spacing m/veh, starting-wave time s, free speed m/s; sd and "
         "q05/q95 from the bootstrap over cycles (thetas held); capacity = "
         "u w k_j / (u + w), veh/s; count RMSE with thetas refit under each "
         "FD, veh\n";
  for (size_t i = 0; i < kColumns.size(); ++i)
    out << (i ? "," : "") << kColumns[i];
  out << "\n";
  for (const LaneFdCalibration& r : result.lanes) {
    out << r.lane << "," << Num(r.detection_range_m) << "," << r.cycles << ","
        << r.cap_cycles << "," << r.capacity_cycles << "," << r.free_samples;
    for (const FdParameterEstimate* e :
         {&r.jam_spacing_m, &r.starting_wave_time_s, &r.free_speed_m_s})
      out << "," << Num(e->prior) << "," << Num(e->value) << "," << Num(e->sd)
          << "," << Num(e->q05) << "," << Num(e->q95) << ","
          << (e->calibrated ? 1 : 0);
    out << "," << Num(r.prior_capacity_veh_s) << "," << Num(r.capacity_veh_s)
        << "," << Num(r.median_v_s) << "," << Num(r.count_rmse_prior) << ","
        << Num(r.count_rmse) << "," << Num(r.objective_prior) << ","
        << Num(r.objective) << "," << r.rounds << "," << (r.converged ? 1 : 0)
        << "," << r.evaluations << "," << Field(r.nlopt_result) << ","
        << r.ceres_failures << "," << r.nlopt_failures << "," << Field(r.note)
        << "\n";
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
      e->sd = csv.NumberOrNan(i++);
      e->q05 = csv.NumberOrNan(i++);
      e->q95 = csv.NumberOrNan(i++);
      e->calibrated = csv.Number(i++) != 0;
    }
    r.fd = {r.jam_spacing_m.value, r.starting_wave_time_s.value,
            r.free_speed_m_s.value};
    r.prior_capacity_veh_s = csv.NumberOrNan(i++);
    r.capacity_veh_s = csv.NumberOrNan(i++);
    r.median_v_s = csv.NumberOrNan(i++);
    r.count_rmse_prior = csv.NumberOrNan(i++);
    r.count_rmse = csv.NumberOrNan(i++);
    r.objective_prior = csv.NumberOrNan(i++);
    r.objective = csv.NumberOrNan(i++);
    r.rounds = static_cast<int>(csv.Number(i++));
    r.converged = csv.Number(i++) != 0;
    r.evaluations = static_cast<int>(csv.Number(i++));
    r.nlopt_result = csv.Text(i++);
    r.ceres_failures = static_cast<int>(csv.Number(i++));
    r.nlopt_failures = static_cast<int>(csv.Number(i++));
    r.note = csv.Text(i++);
    lanes.push_back(r);
  }
  return lanes;
}

std::string FdCalibrationSection(const std::vector<LaneFdCalibration>& lanes) {
  std::ostringstream o;
  o << "<section id=\"calibration\"><h2>Fundamental-diagram calibration</h2>"
       "<p class=note>Per lane: calibrated value [5%, 95% bootstrap over "
       "cycles, thetas held] and the prior in grey; a parameter the data do "
       "not identify keeps its prior (note). Count RMSE with the thetas "
       "refit under the prior and under the calibrated FD.</p><table><tr>"
       "<th>lane</th><th>cycles</th><th>at N_cap</th><th>jam spacing, m</th>"
       "<th>t^S, s</th><th>free speed, m/s</th><th>capacity, veh/h</th>"
       "<th>median v_s, veh/h</th><th>count RMSE prior &rarr; calibrated, "
       "veh</th><th>rounds</th><th>NLopt</th><th class=l>note</th></tr>";
  auto param = [](const FdParameterEstimate& e, int digits) {
    std::string s = F(e.value, digits);
    if (e.calibrated)
      s += " [" + F(e.q05, digits) + ", " + F(e.q95, digits) + "]";
    else
      s += " (kept)";
    return s + " <span class=note>" + F(e.prior, digits) + "</span>";
  };
  for (const LaneFdCalibration& r : lanes) {
    o << "<tr><td class=l>" << HtmlEscape(r.lane) << "</td><td>" << r.cycles
      << "</td><td>" << r.cap_cycles << "</td><td>" << param(r.jam_spacing_m, 2)
      << "</td><td>" << param(r.starting_wave_time_s, 1) << "</td><td>"
      << param(r.free_speed_m_s, 1) << "</td><td>"
      << F(3600 * r.capacity_veh_s, 0) << "</td><td>"
      << F(3600 * r.median_v_s, 0) << "</td><td>" << F(r.count_rmse_prior, 3)
      << " &rarr; " << F(r.count_rmse, 3) << "</td><td>" << r.rounds
      << (r.converged ? "" : " (not converged)") << "</td><td>"
      << HtmlEscape(r.nlopt_result) << "</td><td class=l>" << HtmlEscape(r.note)
      << "</td></tr>";
  }
  o << "</table><div class=row>";
  for (const LaneFdCalibration& r : lanes) {
    SvgPlot plot("Lane " + r.lane + ": fundamental diagram", "density, veh/km",
                 "flow, veh/h", 380, 240);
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
  o << "</div></section>";
  return o.str();
}

}  // namespace d2tsc
