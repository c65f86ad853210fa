#include "estimation/io/detector_log.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "estimation/io/csv_reader.h"
#include "estimation/io/export_checks.h"
#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

bool IsInteger(double v) { return std::abs(v - std::round(v)) < 1e-9; }

}  // namespace

double CycleTiming::GreenStart(int position) const {
  double t = start_s;
  for (int p = 0; p < position; ++p) t += green_s[p] + Yellow(p) + AllRed(p);
  return t;
}

void DetectorLogOptions::Validate() const {
  if (!(count_capacity_factor >= 1.0))
    throw OptionError("count_capacity_factor", "must be at least 1");
  if (!(max_flow_veh_per_s > 0.0))
    throw OptionError("max_flow_veh_per_s", "must be positive");
  if (!(timing_tolerance_s >= 0.0))
    throw OptionError("timing_tolerance_s", "must be non-negative");
  if (!(gap_factor > 1.0)) throw OptionError("gap_factor", "must exceed 1");
  if (!(max_rejected_share >= 0.0 && max_rejected_share <= 1.0))
    throw OptionError("max_rejected_share", "must be in [0, 1]");
}

std::string DetectorLogSummary::ToString() const {
  std::ostringstream s;
  for (const FileReadSummary* f : {&counts, &flows, &timing})
    s << f->file << ": read " << f->read << " = kept " << f->kept
      << " + rejected " << f->rejected << "\n";
  s << "gaps: " << gaps << "\n";
  return s.str();
}

std::vector<std::string> CountsHeader() {
  return {"time_s", "lane", "count_veh"};
}

std::vector<std::string> FlowsHeader() {
  return {"interval_start_s", "lane", "flow_veh"};
}

std::vector<std::string> TimingHeader(int phases, bool per_phase_clearance) {
  std::vector<std::string> h = {"cycle_start_s", "cycle_s", "phase_order"};
  for (int p = 1; p <= phases; ++p)
    h.push_back("green_" + std::to_string(p) + "_s");
  if (!per_phase_clearance) {
    h.push_back("yellow_s");
    h.push_back("all_red_s");
    return h;
  }
  for (int p = 1; p <= phases; ++p)
    h.push_back("yellow_" + std::to_string(p) + "_s");
  for (int p = 1; p <= phases; ++p)
    h.push_back("all_red_" + std::to_string(p) + "_s");
  return h;
}

namespace {

// Per-lane time-series rows share the checks for unknown lane, duplicate and
// unsorted timestamps, negative and non-integer values.
struct SeriesRow {
  int lane;
  double time;
  double value;
};

bool CheckSeriesRow(const CsvReader& csv, const Intersection& x,
                    const std::vector<double>& last_time, RejectLog* rejects,
                    SeriesRow* row) {
  const std::string lane_id = csv.Text(1);
  row->time = csv.Number(0);
  row->value = csv.Number(2);
  auto lane = x.LaneIndex(lane_id);
  const std::string& f = csv.path();
  if (!lane) {
    rejects->Add(f, csv.line(), RejectReason::kUnknownLane, "lane=" + lane_id);
    return false;
  }
  row->lane = *lane;
  const double prev = last_time[*lane];
  if (row->time == prev) {
    rejects->Add(f, csv.line(), RejectReason::kDuplicateTime,
                 "lane=" + lane_id + " time=" + Num(row->time));
    return false;
  }
  if (row->time < prev) {
    rejects->Add(
        f, csv.line(), RejectReason::kUnsortedTime,
        "lane=" + lane_id + " time=" + Num(row->time) + " after " + Num(prev));
    return false;
  }
  if (row->value < 0) {
    rejects->Add(f, csv.line(), RejectReason::kNegativeValue,
                 "lane=" + lane_id + " value=" + Num(row->value));
    return false;
  }
  if (!IsInteger(row->value)) {
    rejects->Add(f, csv.line(), RejectReason::kNonIntegerValue,
                 "lane=" + lane_id + " value=" + Num(row->value));
    return false;
  }
  return true;
}

void ReadCounts(const Intersection& x, const std::string& path,
                const DetectorLogOptions& o, DetectorLog* log,
                RejectLog* rejects, FileReadSummary* s) {
  CsvReader csv(path);
  csv.RequireHeader(CountsHeader());
  std::vector<double> last(x.lanes.size(), -INFINITY);
  std::vector<int> last_line(x.lanes.size(), 0);
  s->file = path;
  const int before = rejects->rejected_rows();
  while (csv.Next()) {
    ++s->read;
    SeriesRow row;
    if (!CheckSeriesRow(csv, x, last, rejects, &row)) continue;
    const double cap = std::floor(
        o.count_capacity_factor * x.lanes[row.lane].capacity_veh() + 1e-9);
    if (row.value > cap) {
      rejects->Add(path, csv.line(), RejectReason::kAboveCapacity,
                   "lane=" + x.lanes[row.lane].id + " count=" + Num(row.value) +
                       " above " + Num(cap));
      continue;
    }
    const double gap_limit = o.gap_factor * x.count_interval_s;
    if (std::isfinite(last[row.lane]) && row.time - last[row.lane] > gap_limit)
      rejects->Add(path, csv.line(), RejectReason::kGap,
                   "lane=" + x.lanes[row.lane].id + " no samples between " +
                       Num(last[row.lane]) + " and " + Num(row.time) + " s");
    last[row.lane] = row.time;
    log->counts[row.lane].time_s.push_back(row.time);
    log->counts[row.lane].count_veh.push_back(row.value);
    ++s->kept;
  }
  s->rejected = rejects->rejected_rows() - before;
}

void ReadFlows(const Intersection& x, const std::string& path,
               const DetectorLogOptions& o, DetectorLog* log,
               RejectLog* rejects, FileReadSummary* s) {
  CsvReader csv(path);
  csv.RequireHeader(FlowsHeader());
  std::vector<double> last(x.lanes.size(), -INFINITY);
  s->file = path;
  const int before = rejects->rejected_rows();
  const double max_flow = o.max_flow_veh_per_s * x.flow_interval_s;
  while (csv.Next()) {
    ++s->read;
    SeriesRow row;
    if (!CheckSeriesRow(csv, x, last, rejects, &row)) continue;
    const std::string& id = x.lanes[row.lane].id;
    if (row.value > max_flow) {
      rejects->Add(
          path, csv.line(), RejectReason::kAboveCapacity,
          "lane=" + id + " flow=" + Num(row.value) + " above " + Num(max_flow));
      continue;
    }
    if (std::isfinite(last[row.lane]) &&
        row.time < last[row.lane] + x.flow_interval_s - 1e-6) {
      rejects->Add(path, csv.line(), RejectReason::kOverlap,
                   "lane=" + id + " interval at " + Num(row.time) +
                       " overlaps the one at " + Num(last[row.lane]));
      continue;
    }
    if (std::isfinite(last[row.lane]) &&
        row.time > last[row.lane] + x.flow_interval_s + 1e-6)
      rejects->Add(path, csv.line(), RejectReason::kGap,
                   "lane=" + id + " no flow between " +
                       Num(last[row.lane] + x.flow_interval_s) + " and " +
                       Num(row.time) + " s");
    last[row.lane] = row.time;
    log->flows[row.lane].push_back({row.time, row.value});
    ++s->kept;
  }
  s->rejected = rejects->rejected_rows() - before;
}

void ReadTiming(const Intersection& x, const std::string& path,
                const DetectorLogOptions& o, DetectorLog* log,
                RejectLog* rejects, FileReadSummary* s) {
  CsvReader csv(path);
  const int phases = x.phases_per_cycle();
  const bool per_phase = csv.header() == TimingHeader(phases, true);
  csv.RequireHeader(TimingHeader(phases, per_phase));
  s->file = path;
  const int before = rejects->rejected_rows();
  double prev_end = -INFINITY;
  while (csv.Next()) {
    ++s->read;
    CycleTiming c;
    c.line = csv.line();
    c.start_s = csv.Number(0);
    c.cycle_s = csv.Number(1);
    const std::string order = csv.Text(2);
    for (int p = 0; p < phases; ++p) c.green_s.push_back(csv.Number(3 + p));
    if (per_phase) {
      for (int p = 0; p < phases; ++p) {
        c.phase_yellow_s.push_back(csv.Number(3 + phases + p));
        c.phase_all_red_s.push_back(csv.Number(3 + 2 * phases + p));
      }
    } else {
      c.yellow_s = csv.Number(3 + phases);
      c.all_red_s = csv.Number(4 + phases);
    }
    auto oi = x.PhaseOrderIndex(order);
    const std::string at = "cycle at " + Num(c.start_s) + " s: ";
    if (!oi) {
      rejects->Add(path, c.line, RejectReason::kUnknownPhaseOrder,
                   at + "phase_order=" + order);
      continue;
    }
    c.phase_order = *oi;
    // min_green is over the phases served: a green of 0 is a skipped
    // phase, which the per-phase form must give no clearance.
    double total = 0.0, min_green = INFINITY, min_clearance = INFINITY;
    int served = 0, bad_skip = -1;
    for (int p = 0; p < phases; ++p) {
      total += c.green_s[p] + c.Yellow(p) + c.AllRed(p);
      if (!c.Skipped(p)) {
        ++served;
        min_green = std::min(min_green, c.green_s[p]);
      } else if (per_phase && bad_skip < 0 &&
                 (c.phase_yellow_s[p] != 0.0 || c.phase_all_red_s[p] != 0.0)) {
        bad_skip = p;
      }
      min_clearance = std::min({min_clearance, c.Yellow(p), c.AllRed(p)});
    }
    if (!(c.cycle_s > 0) || served == 0 || !(min_green > 0) ||
        !(min_clearance >= 0)) {
      rejects->Add(path, c.line, RejectReason::kNonPositiveDuration,
                   at + "cycle=" + Num(c.cycle_s) +
                       " min green=" + Num(served ? min_green : 0.0) +
                       " min clearance=" + Num(min_clearance) +
                       (served ? "" : " (no phase served)"));
      continue;
    }
    if (bad_skip >= 0) {
      rejects->Add(path, c.line, RejectReason::kNonPositiveDuration,
                   at + "phase " + std::to_string(bad_skip + 1) +
                       " skipped (green 0) but yellow=" +
                       Num(c.phase_yellow_s[bad_skip]) +
                       " all-red=" + Num(c.phase_all_red_s[bad_skip]));
      continue;
    }
    const TimingLimits& lim = x.limits;
    // The minimum cycle is a plan's: a cycle that skipped a phase is
    // shorter by that phase.
    if (c.cycle_s > lim.max_cycle_s + o.timing_tolerance_s ||
        (served == phases &&
         c.cycle_s < lim.min_cycle_s - o.timing_tolerance_s) ||
        min_green < lim.min_green_s - o.timing_tolerance_s) {
      rejects->Add(path, c.line, RejectReason::kOutsideTimingLimits,
                   at + "cycle=" + Num(c.cycle_s) +
                       " min green=" + Num(min_green) +
                       " outside intersection.json's limits "
                       "(cycle " +
                       Num(lim.min_cycle_s) + "-" + Num(lim.max_cycle_s) +
                       " s, green >= " + Num(lim.min_green_s) + " s)");
      continue;
    }
    if (std::abs(total - c.cycle_s) > o.timing_tolerance_s) {
      rejects->Add(path, c.line, RejectReason::kGreensDoNotAddUp,
                   at + "greens+yellows+all-reds=" + Num(total) +
                       " but cycle=" + Num(c.cycle_s));
      continue;
    }
    if (c.start_s == (log->cycles.empty() ? NAN : log->cycles.back().start_s)) {
      rejects->Add(path, c.line, RejectReason::kDuplicateTime,
                   at + "duplicate");
      continue;
    }
    if (c.start_s < prev_end - o.timing_tolerance_s) {
      rejects->Add(
          path, c.line,
          log->cycles.empty() || c.start_s > log->cycles.back().start_s
              ? RejectReason::kOverlap
              : RejectReason::kUnsortedTime,
          at + "starts before the previous cycle ends at " + Num(prev_end));
      continue;
    }
    if (c.start_s > prev_end + o.timing_tolerance_s && std::isfinite(prev_end))
      rejects->Add(path, c.line, RejectReason::kGap,
                   "no timing between " + Num(prev_end) + " and " +
                       Num(c.start_s) + " s");
    prev_end = c.end_s();
    log->cycles.push_back(c);
    ++s->kept;
  }
  s->rejected = rejects->rejected_rows() - before;
}

}  // namespace

DetectorLog ReadDetectorLog(const Intersection& intersection,
                            const std::string& counts_path,
                            const std::string& flows_path,
                            const std::string& timing_path,
                            const DetectorLogOptions& options,
                            RejectLog* rejects, DetectorLogSummary* summary) {
  options.Validate();
  DetectorLog log;
  log.counts.resize(intersection.lanes.size());
  log.flows.resize(intersection.lanes.size());
  const int gaps_before = rejects->gaps();
  ReadCounts(intersection, counts_path, options, &log, rejects,
             &summary->counts);
  ReadFlows(intersection, flows_path, options, &log, rejects, &summary->flows);
  ReadTiming(intersection, timing_path, options, &log, rejects,
             &summary->timing);
  summary->gaps = rejects->gaps() - gaps_before;
  if (options.check_export)
    CheckDetectorExport(intersection, log, *summary, *rejects, options);
  return log;
}

}  // namespace d2tsc
