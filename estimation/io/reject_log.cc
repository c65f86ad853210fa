#include "estimation/io/reject_log.h"

#include <fstream>

#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"

namespace d2tsc {

const char* RejectReasonName(RejectReason reason) {
  switch (reason) {
    case RejectReason::kNegativeValue:
      return "negative_value";
    case RejectReason::kNonIntegerValue:
      return "non_integer_value";
    case RejectReason::kAboveCapacity:
      return "above_capacity";
    case RejectReason::kUnknownLane:
      return "unknown_lane";
    case RejectReason::kUnknownPhaseOrder:
      return "unknown_phase_order";
    case RejectReason::kDuplicateTime:
      return "duplicate_time";
    case RejectReason::kUnsortedTime:
      return "unsorted_time";
    case RejectReason::kGreensDoNotAddUp:
      return "greens_do_not_add_up";
    case RejectReason::kNonPositiveDuration:
      return "non_positive_duration";
    case RejectReason::kOutsideTimingLimits:
      return "outside_timing_limits";
    case RejectReason::kOverlap:
      return "overlap";
    case RejectReason::kGap:
      return "gap";
  }
  return "unknown";
}

void RejectLog::Add(const std::string& file, int line, RejectReason reason,
                    std::string detail) {
  entries_.push_back({file, line, reason, std::move(detail)});
}

int RejectLog::rejected_rows() const {
  int n = 0;
  for (const Reject& r : entries_) n += r.reason != RejectReason::kGap;
  return n;
}

int RejectLog::gaps() const {
  return static_cast<int>(entries_.size()) - rejected_rows();
}

std::map<std::string, int> RejectLog::CountByReason() const {
  std::map<std::string, int> out;
  for (const Reject& r : entries_) ++out[RejectReasonName(r.reason)];
  return out;
}

void RejectLog::WriteCsv(const std::string& path,
                         const std::string& header) const {
  OutputFile file(path);
  std::ostream& out = file.stream();
  out << header;
  out << "# one row per input row set aside (or per gap between kept rows)\n"
         "# file: input file; line: its line (for a gap, the row after it);\n"
         "# reason: code; detail: what was wrong, with the value\n";
  out << "file,line,reason,detail\n";
  for (const Reject& r : entries_) {
    std::string detail = r.detail;
    for (char& c : detail)
      if (c == ',' || c == '\n') c = ';';
    out << r.file << ',' << r.line << ',' << RejectReasonName(r.reason) << ','
        << detail << '\n';
  }
  file.Commit();
}

}  // namespace d2tsc
