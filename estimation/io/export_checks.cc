#include "estimation/io/export_checks.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "estimation/io/estimate_writer.h"
#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

// The reason most rows of `file` were rejected, with its count.
std::string TopReason(const RejectLog& rejects, const std::string& file) {
  std::map<RejectReason, int> n;
  for (const Reject& r : rejects.entries())
    if (r.file == file && r.reason != RejectReason::kGap) ++n[r.reason];
  if (n.empty()) return "none";
  auto top = std::max_element(
      n.begin(), n.end(),
      [](const auto& a, const auto& b) { return a.second < b.second; });
  std::string example;
  for (const Reject& r : rejects.entries())
    if (r.file == file && r.reason == top->first) {
      example = " (line " + std::to_string(r.line) + ": " + r.detail + ")";
      break;
    }
  return std::string(RejectReasonName(top->first)) + " " +
         std::to_string(top->second) + " rows" + example;
}

void CheckRows(const FileReadSummary& s, const RejectLog& rejects,
               const DetectorLogOptions& o) {
  if (s.read == 0)
    throw InputError(s.file, 0, "", "",
                     "no data rows (only a header and comments)");
  if (s.kept == 0)
    throw InputError(s.file, 0, "", "",
                     "every one of its " + std::to_string(s.read) +
                         " rows was rejected; most for " +
                         TopReason(rejects, s.file) + "; see rejects.csv");
  const double share = static_cast<double>(s.rejected) / s.read;
  if (share > o.max_rejected_share)
    throw InputError(s.file, 0, "", "",
                     std::to_string(s.rejected) + " of " +
                         std::to_string(s.read) + " rows rejected (above " +
                         FormatNumber(100 * o.max_rejected_share) +
                         "%, --max-rejected-share); most for " +
                         TopReason(rejects, s.file) + "; see rejects.csv");
}

// The median step between consecutive timestamps over all lanes; NaN when
// no lane has two.
double MedianStep(const std::vector<std::vector<double>>& times) {
  std::vector<double> steps;
  for (const auto& t : times)
    for (size_t i = 1; i < t.size(); ++i) steps.push_back(t[i] - t[i - 1]);
  if (steps.empty()) return NAN;
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2,
                   steps.end());
  return steps[steps.size() / 2];
}

void CheckStep(const std::string& file, const char* what, double step,
               double expected, const char* field) {
  if (std::isnan(step) || std::abs(step - expected) <= 0.25 * expected) return;
  std::string hint;
  if (std::abs(step / expected - 1000.0) < 250.0)
    hint = ": timestamps in milliseconds? The files use seconds";
  throw InputError(file, 0, "", FormatNumber(step),
                   std::string(what) + " are " + FormatNumber(step) +
                       " s apart (median step), but intersection.json's " +
                       field + " is " + FormatNumber(expected) + " s" + hint);
}

}  // namespace

void CheckDetectorExport(const Intersection& x, const DetectorLog& log,
                         const DetectorLogSummary& s, const RejectLog& rejects,
                         const DetectorLogOptions& o) {
  for (const FileReadSummary* f : {&s.counts, &s.flows, &s.timing})
    CheckRows(*f, rejects, o);
  std::vector<std::vector<double>> count_times, flow_times;
  for (const auto& c : log.counts) count_times.push_back(c.time_s);
  for (const auto& f : log.flows) {
    flow_times.emplace_back();
    for (const auto& interval : f)
      flow_times.back().push_back(interval.start_s);
  }
  CheckStep(s.counts.file, "count samples", MedianStep(count_times),
            x.count_interval_s, "count_interval_s");
  CheckStep(s.flows.file, "flow intervals", MedianStep(flow_times),
            x.flow_interval_s, "flow_interval_s");
  std::string no_flows, no_counts;
  for (size_t l = 0; l < x.lanes.size(); ++l) {
    const bool counts = !log.counts[l].time_s.empty();
    const bool flows = !log.flows[l].empty();
    if (counts && !flows)
      no_flows += (no_flows.empty() ? "" : " ") + x.lanes[l].id;
    if (flows && !counts)
      no_counts += (no_counts.empty() ? "" : " ") + x.lanes[l].id;
  }
  if (!no_flows.empty())
    throw InputError(s.flows.file, 0, "lane", no_flows,
                     "lanes with counts but no flow rows: their lane-cycles "
                     "would have no flow and drop out of the rewards");
  if (!no_counts.empty())
    throw InputError(s.counts.file, 0, "lane", no_counts,
                     "lanes with flows but no count rows: nothing to fit");
}

}  // namespace d2tsc
