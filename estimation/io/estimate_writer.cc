#include "estimation/io/estimate_writer.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <utility>

#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"

namespace d2tsc {

std::string FormatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // printf's "%.6g" by the standard's definition, without printf's format
  // parsing and locale: a day's lane_cycles.csv is a million numbers.
  char buf[32];
  const std::to_chars_result r =
      std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 6);
  return std::string(buf, r.ptr);
}

namespace {

using Columns = std::vector<std::pair<std::string, std::string>>;

OutputFile Open(const std::string& path, const std::string& header,
                const Columns& columns) {
  OutputFile out(path);
  out << header;
  for (const auto& [name, doc] : columns)
    out << "# " << name << ": " << doc << "\n";
  for (size_t i = 0; i < columns.size(); ++i)
    out << (i ? "," : "") << columns[i].first;
  out << "\n";
  return out;
}

void AddSummaryColumns(Columns* c, const std::string& name,
                       const std::string& what) {
  c->push_back({name + "_mean", "posterior mean of " + what});
  c->push_back({name + "_sd", "posterior sd of " + what});
  c->push_back({name + "_q05", "5% posterior quantile of " + what});
  c->push_back({name + "_q25", "25% posterior quantile of " + what});
  c->push_back({name + "_q50", "posterior median of " + what});
  c->push_back({name + "_q75", "75% posterior quantile of " + what});
  c->push_back({name + "_q95", "95% posterior quantile of " + what});
}

void AddPredictiveColumns(Columns* c, const std::string& name,
                          const std::string& what) {
  for (size_t i = 0; i < kPredictiveLevels.size(); ++i)
    c->push_back({name + "_" + PredictiveLevelName(i),
                  FormatNumber(100 * kPredictiveLevels[i]) +
                      "% predictive quantile of " + what +
                      " with the model's error (interval calibration); nan "
                      "without one"});
}

void PutPredictive(std::ostream& out, const PredictiveQuantiles& p) {
  for (double q : p.q) out << ',' << FormatNumber(p.valid ? q : NAN);
}

void PutSummary(std::ostream& out, const PosteriorSummary& s) {
  out << ',' << FormatNumber(s.mean) << ',' << FormatNumber(s.sd) << ','
      << FormatNumber(s.q05) << ',' << FormatNumber(s.q25) << ','
      << FormatNumber(s.q50) << ',' << FormatNumber(s.q75) << ','
      << FormatNumber(s.q95);
}

}  // namespace

void WriteLaneCyclesCsv(const std::string& path, const std::string& header,
                        const Intersection& x,
                        const std::vector<LaneCycle>& cycles,
                        const std::vector<LaneCycleEstimate>& estimates,
                        bool residual_model) {
  const std::string third = residual_model ? "r0" : "xi0";
  Columns cols = {
      {"lane", "lane id"},
      {"cycle_start_s", "start of the lane's red, s"},
      {"red_s", "effective red T_r (yellow and all-red count as red), s"},
      {"green_s", "green T_g, s"},
      {"phase_order", "phase order of the cycle holding the green"},
      {"interval_start_s", "reward interval holding the cycle's midpoint, s"},
      {"samples", "5-s count samples in the cycle"},
      {"cycle_flow_veh",
       "cycle flow x^{f,c} split from the interval flows, veh"},
      {"status", "ok, or why the lane-cycle was not fitted"},
  };
  AddSummaryColumns(&cols, "v_n_veh_s", "the arrival rate v_n, veh/s");
  AddSummaryColumns(&cols, "v_s_veh_s", "the saturation flow v_s, veh/s");
  AddSummaryColumns(&cols, third + "_veh",
                    residual_model
                        ? "the residual queue r_0 at the red's start, veh"
                        : "the initial count xi_0, veh");
  AddSummaryColumns(&cols, "max_queue_m",
                    "the max queue length (shockwave), m");
  AddSummaryColumns(&cols, "delay_veh_s",
                    "the lane's total delay in the cycle, veh s");
  for (const std::string& n :
       {std::string("v_n"), std::string("v_s"), third, std::string("delay")}) {
    cols.push_back({std::string("rhat_") + n,
                    std::string("rank-normalised split R-hat of ") + n});
    cols.push_back(
        {std::string("ess_bulk_") + n, std::string("bulk ESS of ") + n});
    cols.push_back(
        {std::string("ess_tail_") + n, std::string("tail ESS of ") + n});
  }
  if (residual_model) {
    AddSummaryColumns(&cols, "end_residual_veh",
                      "the queue left at the cycle's end, veh");
    cols.push_back({"cleared_share", "share of draws whose queue cleared"});
  }
  cols.push_back({"acceptance", "MH acceptance rate after warm-up"});
  cols.push_back({"attempts",
                  "times the chains ran: more than 1 where R-hat or ESS "
                  "failed and the chains ran on, twice as long each time, "
                  "with a proposal learned from the draws before"});
  cols.push_back({"draws", "posterior draws summarised"});
  cols.push_back(
      {"nonfinite", "likelihood evaluations that were NaN (rejected)"});
  cols.push_back(
      {"oversaturated_share", "share of draws whose queue outlasts the cycle"});
  cols.push_back({"beyond_range_share",
                  "share of draws with max queue beyond the detection range"});
  cols.push_back(
      {"flags",
       "semicolon-separated flags: oversaturated, beyond_range, rhat, low_ess, "
       "count_gap, flow_fallback, nonfinite, few_accepted, methods_disagree, "
       "ceres_failed, proposal_fallback, at_storage, long_queue, "
       "nearly_cleared"});
  cols.push_back({"ceres_v_n_veh_s",
                  "Ceres smoothed-fit optimum of v_n (method ceres/both)"});
  cols.push_back({"ceres_v_s_veh_s", "Ceres optimum of v_s"});
  cols.push_back({"ceres_" + third + "_veh", "Ceres optimum of " + third});
  cols.push_back({"ceres_cost", "0.5 |whitened residual|^2 at the optimum"});
  cols.push_back(
      {"ceres_termination", "Ceres termination type of the best start"});
  cols.push_back({"ceres_iterations", "Ceres iterations of the best start"});
  AddPredictiveColumns(&cols, "max_queue_m", "the max queue, m");
  AddPredictiveColumns(&cols, "delay_veh_s", "the lane-cycle's delay, veh s");
  OutputFile file = Open(path, header, cols);
  std::ostream& out = file.stream();
  for (size_t i = 0; i < cycles.size(); ++i) {
    const LaneCycle& c = cycles[i];
    const LaneCycleEstimate& e = estimates[i];
    out << x.lanes[c.lane].id << ',' << FormatNumber(c.start_s) << ','
        << FormatNumber(c.red_s) << ',' << FormatNumber(c.green_s) << ','
        << x.phase_orders[c.phase_order].id << ','
        << FormatNumber(c.interval_start_s) << ',' << c.t_s.size() << ','
        << FormatNumber(c.cycle_flow_veh) << ',' << FitStatusName(e.status);
    const bool ok = e.status == FitStatus::kOk;
    const PosteriorSummary none{NAN, NAN, NAN, NAN, NAN, NAN, NAN};
    for (const PosteriorSummary* s :
         {&e.v_n, &e.v_s, &e.xi0, &e.max_queue_m, &e.delay_veh_s})
      PutSummary(out, ok ? *s : none);
    for (const ConvergenceDiagnostics& d : e.diagnostics)
      out << ',' << FormatNumber(ok ? d.rhat : NAN) << ','
          << FormatNumber(ok ? d.ess_bulk : NAN) << ','
          << FormatNumber(ok ? d.ess_tail : NAN);
    if (residual_model) {
      PutSummary(out, ok ? e.end_residual_veh : none);
      out << ',' << FormatNumber(ok ? e.cleared_share : NAN);
    }
    out << ',' << FormatNumber(ok ? e.acceptance : NAN) << ','
        << e.sampler_attempts << ',' << e.draws << ',' << e.nonfinite << ','
        << FormatNumber(ok ? e.oversaturated_share : NAN) << ','
        << FormatNumber(ok ? e.beyond_range_share : NAN) << ','
        << FlagNames(e.flags) << ','
        << FormatNumber(e.has_ceres ? e.ceres_theta.v_n : NAN) << ','
        << FormatNumber(e.has_ceres ? e.ceres_theta.v_s : NAN) << ','
        << FormatNumber(e.has_ceres ? e.ceres_theta.xi0 : NAN) << ','
        << FormatNumber(e.has_ceres ? e.ceres_cost : NAN) << ','
        << (e.has_ceres ? e.ceres_termination : "") << ','
        << (e.has_ceres ? e.ceres_iterations : 0);
    PutPredictive(out, e.max_queue_predictive);
    PutPredictive(out, e.delay_predictive);
    out << '\n';
  }
  file.Commit();
}

void WriteGpKernelsCsv(const std::string& path, const std::string& header,
                       const Intersection& x,
                       const std::vector<LaneKernel>& kernels) {
  const Columns cols = {
      {"lane", "lane id"},
      {"shape", "smooth part: se (squared exponential) or exp (exponential)"},
      {"h0_veh2", "variance of the smooth part, veh^2"},
      {"length_scale_s", "its length scale lambda, s"},
      {"eta_veh", "sd of the white part, veh"},
      {"learned", "1 if learned from the lane's residuals, 0 if the start"},
      {"log_likelihood", "residuals' GP log-likelihood at this kernel"},
      {"start_log_likelihood", "the same at the start kernel"},
      {"lane_cycles", "residual vectors used"},
      {"note", "why not learned, or how the search ended"},
  };
  OutputFile file = Open(path, header, cols);
  std::ostream& out = file.stream();
  for (const LaneKernel& k : kernels) {
    const GpKernelOptions& g = k.fit.kernel;
    out << x.lanes[k.lane].id << ','
        << (g.shape == GpKernelShape::kExponential ? "exp" : "se") << ','
        << FormatNumber(g.h0) << ',' << FormatNumber(g.length_scale_s) << ','
        << FormatNumber(g.eta) << ',' << (k.fit.fitted ? 1 : 0) << ','
        << FormatNumber(k.fit.log_likelihood) << ','
        << FormatNumber(k.fit.start_log_likelihood) << ','
        << k.fit.residual_sets << ',' << k.fit.note << '\n';
  }
  file.Commit();
}

void WriteRewardsCsv(const std::string& path, const std::string& header,
                     const std::vector<IntervalReward>& rewards) {
  Columns cols = {
      {"interval_start_s", "start of the flow interval, s"},
      {"lane_cycles",
       "signalized lane-cycles whose midpoint is in the interval"},
      {"fitted", "of which fitted and used"},
      {"flagged", "of the fitted, with any flag"},
      {"flow_veh", "sum of the fitted lane-cycles' cycle flows, veh"},
  };
  AddSummaryColumns(&cols, "total_delay_veh_s",
                    "the sum of lane-cycle delays, veh s");
  AddSummaryColumns(&cols, "reward_flow_weighted",
                    "the paper's reward sum(d x^f)/sum(x^f), veh s");
  AddSummaryColumns(&cols, "delay_per_vehicle_s", "sum(d)/sum(x^f), s/veh");
  AddPredictiveColumns(&cols, "total_delay_veh_s", "the total delay, veh s");
  AddPredictiveColumns(&cols, "reward_flow_weighted",
                       "the reward (the total's relative error), veh s");
  AddPredictiveColumns(&cols, "delay_per_vehicle_s",
                       "the delay per vehicle, s/veh");
  OutputFile file = Open(path, header, cols);
  std::ostream& out = file.stream();
  for (const IntervalReward& r : rewards) {
    out << FormatNumber(r.interval_start_s) << ',' << r.lane_cycles << ','
        << r.fitted << ',' << r.flagged << ',' << FormatNumber(r.flow_veh);
    PutSummary(out, r.total_delay_veh_s);
    PutSummary(out, r.reward_flow_weighted);
    PutSummary(out, r.delay_per_vehicle_s);
    PutPredictive(out, r.total_delay_predictive);
    PutPredictive(out, r.reward_predictive);
    PutPredictive(out, r.delay_per_vehicle_predictive);
    out << '\n';
  }
  file.Commit();
}

}  // namespace d2tsc
