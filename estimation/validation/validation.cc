#include "estimation/validation/validation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/io/csv_reader.h"
#include "estimation/io/detector_log.h"
#include "estimation/io/estimate_writer.h"
#include "estimation/io/input_error.h"
#include "estimation/io/intersection.h"
#include "estimation/io/output_file.h"
#include "estimation/validation/clustered_share.h"

namespace d2tsc {

void ValidationOptions::Validate() const {
  if (!(mape_min_queue_m > 0))
    throw OptionError("mape_min_queue_m", "must be positive");
  if (!(mape_min_delay_veh_s > 0))
    throw OptionError("mape_min_delay_veh_s", "must be positive");
  if (!(mape_min_interval_delay_veh_s > 0))
    throw OptionError("mape_min_interval_delay_veh_s", "must be positive");
  if (truth_queue != "max_queue_m" && truth_queue != "max_halted_m")
    throw OptionError(
        "truth_queue",
        "must be max_queue_m or max_halted_m, not '" + truth_queue + "'");
}

namespace {

// Lane and start in milliseconds: "33" and "33.0" are the same cycle.
std::string Key(const std::string& lane, double start_s) {
  return lane + "@" + std::to_string(std::llround(start_s * 1000.0));
}

struct Pair {
  double est, truth, lo50, hi50, lo90, hi90;
  PredictiveQuantiles pred;
  // Rows whose errors go together (ClusteredShare): a lane on a day for
  // lane-cycles, an hour of a day for 5-min intervals.
  long cluster = 0;
};

// An hour of a day's intervals.
long HourCluster(int day, double start_s) {
  return static_cast<long>(day) * 1000000L +
         static_cast<long>(std::floor(start_s / 3600.0));
}

// The predictive CDF at `t`, interpolated between the quantiles; a truth
// tied with several (queues clamped at 0) gets the middle of their levels.
double PredictiveCdf(const PredictiveQuantiles& p, double t) {
  const auto& L = kPredictiveLevels;
  const size_t n = L.size();
  if (t < p.q[0]) return L[0] / 2;
  if (t > p.q[n - 1]) return (1.0 + L[n - 1]) / 2;
  size_t first = n, last = 0;
  for (size_t i = 0; i < n; ++i)
    if (p.q[i] == t) {
      first = std::min(first, i);
      last = i;
    }
  if (first < n) return (L[first] + L[last]) / 2;
  for (size_t i = 0; i + 1 < n; ++i)
    if (p.q[i] < t && t < p.q[i + 1])
      return L[i] + (t - p.q[i]) / (p.q[i + 1] - p.q[i]) * (L[i + 1] - L[i]);
  return 0.5;
}

ErrorMetrics Measure(const std::vector<Pair>& v, double mape_min,
                     bool intervals) {
  ErrorMetrics m;
  m.n = static_cast<int>(v.size());
  if (v.empty()) {
    m.mae = m.bias = m.r2 = m.mape = m.cover50 = m.cover80 = m.cover90 =
        m.cover95 = m.posterior_cover50 = m.posterior_cover90 = NAN;
    m.cover50_se = m.cover90_se = NAN;
    return m;
  }
  double mean_t = 0.0;
  for (const Pair& p : v) mean_t += p.truth / v.size();
  double ss_res = 0.0, ss_tot = 0.0, ape = 0.0;
  bool predictive = intervals;
  int pc[4] = {0, 0, 0, 0};  // 50, 80, 90, 95
  std::vector<double> pit(10, 0.0);
  ClusteredShare post50, post90, pred50, pred90;
  for (const Pair& p : v) {
    const double e = p.est - p.truth;
    m.mae += std::abs(e) / v.size();
    m.bias += e / v.size();
    ss_res += e * e;
    ss_tot += (p.truth - mean_t) * (p.truth - mean_t);
    if (p.truth >= mape_min) {
      ape += std::abs(e) / p.truth;
      ++m.mape_n;
    }
    // A point estimate (NaN bounds) has no interval to cover with.
    if (std::isnan(p.lo90) || std::isnan(p.hi90)) intervals = false;
    post50.Add(p.cluster, p.lo50 <= p.truth && p.truth <= p.hi50);
    post90.Add(p.cluster, p.lo90 <= p.truth && p.truth <= p.hi90);
    if (!p.pred.valid) {
      predictive = false;
      continue;
    }
    const std::array<double, 4> central = {0.5, 0.8, 0.9, 0.95};
    bool inside[4];
    for (int k = 0; k < 4; ++k) {
      inside[k] = p.pred.at((1 - central[k]) / 2) <= p.truth &&
                  p.truth <= p.pred.at((1 + central[k]) / 2);
      pc[k] += inside[k];
    }
    pred50.Add(p.cluster, inside[0]);
    pred90.Add(p.cluster, inside[2]);
    const double f = PredictiveCdf(p.pred, p.truth);
    pit[std::min(9, static_cast<int>(f * 10))] += 1.0 / v.size();
  }
  m.r2 = ss_tot > 0 ? 1.0 - ss_res / ss_tot : NAN;
  m.mape = m.mape_n ? ape / m.mape_n : NAN;
  const double n = static_cast<double>(v.size());
  m.posterior_cover50 = intervals ? post50.share() : NAN;
  m.posterior_cover90 = intervals ? post90.share() : NAN;
  if (predictive) {
    m.cover50 = pc[0] / n;
    m.cover80 = pc[1] / n;
    m.cover90 = pc[2] / n;
    m.cover95 = pc[3] / n;
    m.pit = pit;
    m.cover50_se = pred50.standard_error();
    m.cover90_se = pred90.standard_error();
  } else {
    m.cover50 = m.posterior_cover50;
    m.cover90 = m.posterior_cover90;
    m.cover80 = m.cover95 = NAN;
    m.cover50_se = intervals ? post50.standard_error() : NAN;
    m.cover90_se = intervals ? post90.standard_error() : NAN;
  }
  m.clusters = post90.clusters();
  return m;
}

}  // namespace

ValidationResult ValidateEstimates(const std::string& est_dir,
                                   const std::string& truth_dir,
                                   const ValidationOptions& o) {
  return ValidateEstimates(std::vector<ValidationRun>{{est_dir, truth_dir, ""}},
                           o);
}

ValidationResult ValidateEstimates(const std::vector<ValidationRun>& runs,
                                   const ValidationOptions& o) {
  o.Validate();
  if (runs.empty())
    throw OptionError("runs", "at least one estimates/truth pair");
  ValidationResult r;
  const Intersection x =
      ReadIntersection(runs[0].truth_dir + "/intersection.json");
  int rhat = 0, ess = 0;
  for (size_t day = 0; day < runs.size(); ++day) {
    const std::string& est_dir = runs[day].estimates_dir;
    const std::string& truth_dir = runs[day].truth_dir;
    // Truth per lane-cycle.
    struct Truth {
      double queue, delay;
      bool cleared, lane_end;
      double other_queue;  // NaN when the file has one definition
    };
    std::map<std::string, Truth> truth;
    const bool has_truth = runs[day].has_truth;
    if (!has_truth) r.has_truth = false;
    if (has_truth) {
      CsvReader csv(truth_dir + "/truth_lane_cycles.csv");
      const int lane = csv.ColumnIndex("lane"),
                start = csv.ColumnIndex("cycle_start_s"),
                q = csv.ColumnIndex(o.truth_queue),
                d = csv.ColumnIndex("delay_veh_s");
      const char* other_name =
          o.truth_queue == "max_queue_m" ? "max_halted_m" : "max_queue_m";
      const int other =
          csv.HasColumn(other_name) ? csv.ColumnIndex(other_name) : -1;
      const int cleared =
          csv.HasColumn("cleared") ? csv.ColumnIndex("cleared") : -1;
      const int lane_end =
          csv.HasColumn("at_lane_end") ? csv.ColumnIndex("at_lane_end") : -1;
      std::map<std::string, int> line_of;
      while (csv.Next()) {
        const std::string key = Key(csv.Text(lane), csv.Number(start));
        const auto [seen, fresh] = line_of.emplace(key, csv.line());
        if (!fresh)
          throw InputError(csv.path(), csv.line(), "cycle_start_s",
                           csv.Text(start),
                           "a second truth row for lane " + csv.Text(lane) +
                               " and this cycle (the first is on line " +
                               std::to_string(seen->second) + ")");
        for (int c : {q, d})
          if (csv.Number(c) < 0)
            throw InputError(csv.path(), csv.line(), csv.header()[c],
                             csv.Text(c), "a truth cannot be negative");
        truth[key] = {csv.Number(q), csv.Number(d),
                      cleared < 0 || csv.Number(cleared) != 0.0,
                      lane_end >= 0 && csv.Number(lane_end) != 0.0,
                      other >= 0 ? csv.Number(other) : NAN};
      }
    }
    // Counts for the naive estimator.
    std::map<std::string, std::vector<std::pair<double, double>>> counts;
    {
      CsvReader csv(truth_dir + "/counts.csv");
      csv.RequireHeader(CountsHeader());
      while (csv.Next())
        counts[csv.Text(1)].push_back({csv.Number(0), csv.Number(2)});
    }
    // Estimates.
    CsvReader csv(est_dir + "/lane_cycles.csv");
    auto col = [&](const char* name) { return csv.ColumnIndex(name); };
    const int c_lane = col("lane"), c_start = col("cycle_start_s"),
              c_red = col("red_s"), c_green = col("green_s"),
              c_int = col("interval_start_s"), c_status = col("status"),
              c_flags = col("flags"), c_flow = col("cycle_flow_veh");
    const bool residual_model = csv.HasColumn("r0_veh_mean");
    const int c_vn = col("v_n_veh_s_mean"), c_vs = col("v_s_veh_s_mean"),
              c_third = col(residual_model ? "r0_veh_mean" : "xi0_veh_mean");
    const std::string point =
        o.point == PointEstimate::kMedian ? "_q50" : "_mean";
    const std::string queue_point =
        o.point == PointEstimate::kMean ? "_mean" : "_q50";
    const int cq[5] = {col(("max_queue_m" + queue_point).c_str()),
                       col("max_queue_m_q05"), col("max_queue_m_q25"),
                       col("max_queue_m_q75"), col("max_queue_m_q95")};
    const int cd[5] = {col(("delay_veh_s" + point).c_str()),
                       col("delay_veh_s_q05"), col("delay_veh_s_q25"),
                       col("delay_veh_s_q75"), col("delay_veh_s_q95")};
    auto predictive_columns = [](const CsvReader& c, const std::string& name) {
      std::vector<int> cols;
      for (size_t i = 0; i < kPredictiveLevels.size(); ++i) {
        const std::string n = name + "_" + PredictiveLevelName(i);
        if (!c.HasColumn(n)) return std::vector<int>();
        cols.push_back(c.ColumnIndex(n));
      }
      return cols;
    };
    auto read_predictive = [](const CsvReader& c,
                              const std::vector<int>& cols) {
      PredictiveQuantiles p;
      if (cols.empty()) return p;
      p.valid = true;
      for (size_t i = 0; i < cols.size(); ++i) {
        p.q[i] = c.NumberOrNan(cols[i]);
        if (std::isnan(p.q[i])) p.valid = false;
      }
      return p;
    };
    const std::vector<int> pq = predictive_columns(csv, "max_queue_m"),
                           pd = predictive_columns(csv, "delay_veh_s");
    const int c_qsd = col("max_queue_m_sd"), c_dsd = col("delay_veh_s_sd");
    std::map<double, JoinedInterval> intervals;
    while (csv.Next()) {
      if (csv.Text(c_status) != "ok") continue;
      ++r.estimates_fitted;
      const std::string flags = csv.Text(c_flags);
      const unsigned bits = FlagsFromNames(flags);
      rhat += (bits & kFlagRhat) != 0;
      ess += (bits & kFlagLowEss) != 0;
      static const Truth kNoTruth{NAN, NAN, true, false, NAN};
      auto found = truth.find(Key(csv.Text(c_lane), csv.Number(c_start)));
      if (has_truth && found == truth.end()) {
        ++r.estimates_unmatched;
        continue;
      }
      const Truth* t = has_truth ? &found->second : &kNoTruth;
      JoinedLaneCycle j;
      j.day = static_cast<int>(day);
      j.lane = csv.Text(c_lane);
      j.start_s = csv.Number(c_start);
      j.red_s = csv.Number(c_red);
      j.green_s = csv.Number(c_green);
      j.interval_start_s = csv.Number(c_int);
      j.cycle_flow_veh = csv.Number(c_flow);
      j.flags = flags;
      j.true_queue_m = t->queue;
      j.true_delay_veh_s = t->delay;
      const auto lane = x.LaneIndex(j.lane);
      const double range = lane ? x.lanes[*lane].detection_range_m : 150.0;
      const double spacing = lane ? x.lanes[*lane].fd.jam_spacing_m : 7.5;
      j.label = runs[day].label;
      auto regime = [&](double queue_m) {
        return t->lane_end       ? "lane_end"
               : !t->cleared     ? "oversaturated"
               : queue_m > range ? "beyond_range"
                                 : "undersaturated";
      };
      // Without truth, the estimate's own class.
      j.regime = has_truth                     ? regime(j.true_queue_m)
                 : (bits & kFlagOversaturated) ? "oversaturated"
                 : (bits & kFlagBeyondRange)   ? "beyond_range"
                                               : "in_range";
      if (!std::isnan(t->other_queue)) j.other_regime = regime(t->other_queue);
      j.queue_m = csv.Number(cq[0]);
      j.queue_q05 = csv.NumberOrNan(cq[1]);
      j.queue_q25 = csv.NumberOrNan(cq[2]);
      j.queue_q75 = csv.NumberOrNan(cq[3]);
      j.queue_q95 = csv.NumberOrNan(cq[4]);
      j.delay = csv.Number(cd[0]);
      j.delay_q05 = csv.NumberOrNan(cd[1]);
      j.delay_q25 = csv.NumberOrNan(cd[2]);
      j.delay_q75 = csv.NumberOrNan(cd[3]);
      j.delay_q95 = csv.NumberOrNan(cd[4]);
      j.queue_sd = csv.NumberOrNan(c_qsd);
      j.delay_sd = csv.NumberOrNan(c_dsd);
      j.queue_predictive = read_predictive(csv, pq);
      j.delay_predictive = read_predictive(csv, pd);
      j.residual_model = residual_model;
      j.v_n = csv.NumberOrNan(c_vn);
      j.v_s = csv.NumberOrNan(c_vs);
      j.third = csv.NumberOrNan(c_third);
      const auto& series = counts[j.lane];
      auto lo = std::lower_bound(series.begin(), series.end(),
                                 std::make_pair(j.start_s, -1.0));
      const double end = j.start_s + j.red_s + j.green_s;
      double max_count = 0.0, area = 0.0, prev = j.start_s;
      for (auto it = lo; it != series.end() && it->first < end; ++it) {
        max_count = std::max(max_count, it->second);
        area += it->second * (it->first - prev);
        prev = it->first;
      }
      j.naive_queue_m = max_count * spacing;
      j.naive_delay_veh_s = area;
      JoinedInterval& in = intervals[j.interval_start_s];
      in.day = static_cast<int>(day);
      in.label = runs[day].label;
      in.start_s = j.interval_start_s;
      in.true_delay_veh_s += j.true_delay_veh_s;
      in.any_oversaturated |= (bits & kFlagOversaturated) != 0;
      in.truth_jammed |=
          has_truth && (j.regime == "oversaturated" || j.regime == "lane_end");
      in.naive_delay_veh_s += j.naive_delay_veh_s;
      r.lane_cycles.push_back(j);
    }
    {
      CsvReader rw(est_dir + "/rewards.csv");
      const int s = rw.ColumnIndex("interval_start_s"),
                m = rw.ColumnIndex("total_delay_veh_s" + point),
                a = rw.ColumnIndex("total_delay_veh_s_q05"),
                b = rw.ColumnIndex("total_delay_veh_s_q25"),
                c = rw.ColumnIndex("total_delay_veh_s_q75"),
                d = rw.ColumnIndex("total_delay_veh_s_q95"),
                sd = rw.ColumnIndex("total_delay_veh_s_sd");
      const std::vector<int> pt = predictive_columns(rw, "total_delay_veh_s");
      while (rw.Next()) {
        auto it = intervals.find(rw.Number(s));
        if (it == intervals.end() || std::isnan(rw.NumberOrNan(m))) continue;
        it->second.delay = rw.NumberOrNan(m);
        it->second.delay_q05 = rw.NumberOrNan(a);
        it->second.delay_q25 = rw.NumberOrNan(b);
        it->second.delay_q75 = rw.NumberOrNan(c);
        it->second.delay_q95 = rw.NumberOrNan(d);
        it->second.delay_sd = rw.NumberOrNan(sd);
        it->second.delay_predictive = read_predictive(rw, pt);
        r.intervals.push_back(it->second);
      }
    }
  }
  r.share_rhat_flagged =
      r.estimates_fitted ? static_cast<double>(rhat) / r.estimates_fitted : NAN;
  r.share_ess_flagged =
      r.estimates_fitted ? static_cast<double>(ess) / r.estimates_fitted : NAN;
  {
    std::map<std::string, int> changes;
    for (const JoinedLaneCycle& j : r.lane_cycles)
      if (!j.other_regime.empty() && j.other_regime != j.regime)
        ++changes[j.regime + " -> " + j.other_regime];
    r.regime_changes.assign(changes.begin(), changes.end());
  }
  if (!r.has_truth) return r;  // nothing to measure against
  // Metrics by scope and group.
  using Select = std::function<bool(const JoinedLaneCycle&)>;
  std::vector<std::tuple<std::string, std::string, Select>> groups = {
      {"overall", "all", [](const JoinedLaneCycle&) { return true; }}};
  const char* kRegimes[] = {"undersaturated", "beyond_range", "oversaturated",
                            "lane_end"};
  for (const char* regime : kRegimes)
    groups.push_back({"regime", regime, [regime](const JoinedLaneCycle& j) {
                        return j.regime == regime;
                      }});
  std::vector<std::string> labels;
  for (const ValidationRun& run : runs)
    if (!run.label.empty() &&
        std::find(labels.begin(), labels.end(), run.label) == labels.end())
      labels.push_back(run.label);
  for (const std::string& label : labels) {
    groups.push_back({"label", label, [label](const JoinedLaneCycle& j) {
                        return j.label == label;
                      }});
    for (const char* regime : kRegimes)
      groups.push_back({"label", label + ":" + regime,
                        [label, regime](const JoinedLaneCycle& j) {
                          return j.label == label && j.regime == regime;
                        }});
  }
  for (const Lane& l : x.lanes)
    if (l.signalized)
      groups.push_back({"lane", l.id, [id = l.id](const JoinedLaneCycle& j) {
                          return j.lane == id;
                        }});
  // The model's row and the naive estimator's, of one quantity and group.
  auto add = [&](const std::string& scope, const std::string& group,
                 const char* quantity, const std::vector<Pair>& model,
                 const std::vector<Pair>& naive, double mape_min) {
    r.metrics.push_back(
        {scope, group, quantity, "model", Measure(model, mape_min, true)});
    r.metrics.push_back(
        {scope, group, quantity, "naive", Measure(naive, mape_min, false)});
  };
  // Each lane-cycle's lane on its day, numbered.
  std::vector<long> lane_day(r.lane_cycles.size());
  {
    std::map<std::pair<int, std::string>, long> number;
    for (size_t i = 0; i < lane_day.size(); ++i) {
      const JoinedLaneCycle& j = r.lane_cycles[i];
      lane_day[i] =
          number.try_emplace({j.day, j.lane}, number.size()).first->second;
    }
  }
  for (const auto& [scope, group, select] : groups) {
    std::vector<Pair> q, qn, d, dn;
    // The queue of a lane_end lane-cycle is a lower bound: only its own
    // regime row measures against it.
    const bool queue_rows_of_lane_end =
        group.find("lane_end") != std::string::npos;
    for (const JoinedLaneCycle& j : r.lane_cycles) {
      if (!select(j)) continue;
      const long cluster = lane_day[&j - r.lane_cycles.data()];
      if (j.regime != "lane_end" || queue_rows_of_lane_end) {
        q.push_back({j.queue_m, j.true_queue_m, j.queue_q25, j.queue_q75,
                     j.queue_q05, j.queue_q95, j.queue_predictive, cluster});
        qn.push_back(
            {j.naive_queue_m, j.true_queue_m, 0, 0, 0, 0, {}, cluster});
      }
      d.push_back({j.delay, j.true_delay_veh_s, j.delay_q25, j.delay_q75,
                   j.delay_q05, j.delay_q95, j.delay_predictive, cluster});
      dn.push_back(
          {j.naive_delay_veh_s, j.true_delay_veh_s, 0, 0, 0, 0, {}, cluster});
    }
    add(scope, group, "max_queue_m", q, qn, o.mape_min_queue_m);
    add(scope, group, "delay_veh_s", d, dn, o.mape_min_delay_veh_s);
  }
  // Intervals by the truth: a jam's lane-cycles err together, so the
  // totals of intervals holding one are measured apart.
  std::vector<std::pair<std::string, std::string>> interval_groups = {
      {"overall", "all"}, {"regime", "jammed"}, {"regime", "cleared"}};
  for (const std::string& label : labels)
    interval_groups.push_back({"label", label});
  for (const auto& [scope, group] : interval_groups) {
    std::vector<Pair> id, idn;
    for (const JoinedInterval& in : r.intervals) {
      if (scope == "label" && in.label != group) continue;
      if (scope == "regime" && in.truth_jammed != (group == "jammed")) continue;
      const long hour = HourCluster(in.day, in.start_s);
      id.push_back({in.delay, in.true_delay_veh_s, in.delay_q25, in.delay_q75,
                    in.delay_q05, in.delay_q95, in.delay_predictive, hour});
      idn.push_back(
          {in.naive_delay_veh_s, in.true_delay_veh_s, 0, 0, 0, 0, {}, hour});
    }
    add(scope, group, "interval_delay_veh_s", id, idn,
        o.mape_min_interval_delay_veh_s);
  }
  return r;
}

void WriteMetricsCsv(const std::string& path, const std::string& header,
                     const ValidationResult& r) {
  OutputFile file(path);
  std::ostream& out = file.stream();
  out << header << "# one row per (scope, group, quantity, estimator)\n"
      << "# scope: overall (every lane-cycle), regime, label (the "
         "estimates given that --label; group LABEL or LABEL:REGIME) or lane\n"
      << "# group: the scope's value; regimes from the truth: lane_end = the "
         "queue reached the lane's upstream end (its true length is a lower "
         "bound: max-queue rows other than its own leave it out), "
         "oversaturated = queue never cleared in the green, beyond_range = "
         "true max queue beyond the detection range, else undersaturated; "
         "for interval_delay_veh_s, jammed = an interval holding an "
         "oversaturated or lane_end lane-cycle, else cleared\n"
      << "# quantity: max_queue_m (m per lane-cycle), delay_veh_s (veh s per "
         "lane-cycle) or interval_delay_veh_s (veh s per 5-min interval, all "
         "lanes)\n"
      << "# estimator: model (the estimates) or naive (max 5-s count x jam "
         "spacing as the queue; sum of count x 5 s as the delay)\n"
      << "# n: rows compared; mae, bias: mean absolute and mean signed error "
         "(estimate - truth) in the quantity's unit; r2: 1 - SSE / SST\n"
      << "# mape_n: rows whose truth is at least the --mape-min threshold; "
         "mape: mean absolute percentage error over them (0.1 = 10%)\n"
      << "# cover50, cover80, cover90, cover95: share of truths inside the "
         "central 50/80/90/95% predictive interval (with the model's error; "
         "the posterior's 25-75% and 5-95% where the estimates have no "
         "predictive quantiles)\n"
      << "# posterior_cover50, posterior_cover90: the posterior's own 50/90% "
         "coverage\n"
      << "# pit_0, pit_1, pit_2, pit_3, pit_4, pit_5, pit_6, pit_7, pit_8, "
         "pit_9: share of truths in each tenth of the predictive distribution "
         "(0.1 each when calibrated)\n"
      << "# cover50_se, cover90_se: standard errors of cover50 and cover90 "
         "with rows in correlated clusters (a lane's cycles on one day; the "
         "5-min intervals of one hour of a day), cluster-robust; clusters: "
         "their number (NaN errors below two)\n"
      << "scope,group,quantity,estimator,n,mae,bias,r2,mape_n,mape,cover50,"
         "cover90,cover80,cover95,posterior_cover50,posterior_cover90";
  for (int i = 0; i < 10; ++i) out << ",pit_" << i;
  out << ",cover50_se,cover90_se,clusters\n";
  for (const MetricRow& m : r.metrics) {
    out << m.scope << ',' << m.group << ',' << m.quantity << ',' << m.estimator
        << ',' << m.m.n << ',' << FormatNumber(m.m.mae) << ','
        << FormatNumber(m.m.bias) << ',' << FormatNumber(m.m.r2) << ','
        << m.m.mape_n << ',' << FormatNumber(m.m.mape) << ','
        << FormatNumber(m.m.cover50) << ',' << FormatNumber(m.m.cover90) << ','
        << FormatNumber(m.m.cover80) << ',' << FormatNumber(m.m.cover95) << ','
        << FormatNumber(m.m.posterior_cover50) << ','
        << FormatNumber(m.m.posterior_cover90);
    for (int i = 0; i < 10; ++i)
      out << ',' << FormatNumber(m.m.pit.empty() ? NAN : m.m.pit[i]);
    out << ',' << FormatNumber(m.m.cover50_se) << ','
        << FormatNumber(m.m.cover90_se) << ',' << m.m.clusters << '\n';
  }
  file.Commit();
}

std::string MetricsTable(const ValidationResult& r) {
  std::ostringstream s;
  char line[256];
  std::snprintf(line, sizeof line,
                "%-8s %-15s %-21s %-6s %6s %9s %9s %6s %7s %6s %6s %6s %6s "
                "%6s\n",
                "scope", "group", "quantity", "est.", "n", "MAE", "bias", "R^2",
                "MAPE", "c50", "c80", "c90", "+-se", "c95");
  s << line;
  for (const MetricRow& m : r.metrics) {
    // Per lane and per label:regime rows are in metrics.csv only.
    if (m.scope == "lane" ||
        (m.scope == "label" && m.group.find(':') != std::string::npos))
      continue;
    std::snprintf(
        line, sizeof line,
        "%-8s %-15s %-21s %-6s %6d %9.1f %9.1f %6.3f %6.1f%% %6.3f %6.3f "
        "%6.3f %6.3f %6.3f\n",
        m.scope.c_str(), m.group.c_str(), m.quantity.c_str(),
        m.estimator.c_str(), m.m.n, m.m.mae, m.m.bias, m.m.r2, 100 * m.m.mape,
        m.m.cover50, m.m.cover80, m.m.cover90, m.m.cover90_se, m.m.cover95);
    s << line;
  }
  std::snprintf(line, sizeof line,
                "lane-cycles fitted %d (without truth %d); flagged R-hat "
                "%.1f%%, low ESS %.1f%%\n",
                r.estimates_fitted, r.estimates_unmatched,
                100 * r.share_rhat_flagged, 100 * r.share_ess_flagged);
  s << line;
  if (!r.regime_changes.empty()) {
    int changed = 0;
    for (const auto& [what, n] : r.regime_changes) changed += n;
    s << "regime under the other truth queue definition: " << changed << " of "
      << r.lane_cycles.size() << " lane-cycles change (";
    for (size_t i = 0; i < r.regime_changes.size(); ++i)
      s << (i ? ", " : "") << r.regime_changes[i].first << ' '
        << r.regime_changes[i].second;
    s << ")\n";
  }
  return s.str();
}

}  // namespace d2tsc
