// RejectLog: the rows of the input set aside by validation, each with a
// reason code, plus the gaps found between kept rows. Nothing read is dropped
// without an entry here; rejects.csv is written from it.
#ifndef D2TSC_ESTIMATION_IO_REJECT_LOG_H_
#define D2TSC_ESTIMATION_IO_REJECT_LOG_H_

#include <map>
#include <string>
#include <vector>

namespace d2tsc {

enum class RejectReason {
  kNegativeValue,        // a count or flow below zero
  kNonIntegerValue,      // a count or flow with a fractional part
  kAboveCapacity,        // count above N_cap, flow above the lane's maximum
  kUnknownLane,          // lane id absent from intersection.json
  kUnknownPhaseOrder,    // phase order absent from intersection.json
  kDuplicateTime,        // same lane and timestamp seen before
  kUnsortedTime,         // timestamp earlier than the lane's previous row
  kGreensDoNotAddUp,     // sum of greens + yellows + all-reds != cycle
  kNonPositiveDuration,  // zero or negative cycle or green
  kOutsideTimingLimits,  // cycle or green outside intersection.json's limits
  kOverlap,              // cycle or interval starts before the previous ended
  kGap,                  // missing samples/intervals/cycles between rows
};

const char* RejectReasonName(RejectReason reason);

struct Reject {
  std::string file;
  int line = 0;  // line of the rejected row; for a gap, the row after it
  RejectReason reason;
  std::string detail;
};

class RejectLog {
 public:
  void Add(const std::string& file, int line, RejectReason reason,
           std::string detail);
  const std::vector<Reject>& entries() const { return entries_; }
  // Rows rejected (gaps are not rows and are not counted here).
  int rejected_rows() const;
  int gaps() const;
  std::map<std::string, int> CountByReason() const;
  // Writes rejects.csv: file,line,reason,detail.
  void WriteCsv(const std::string& path, const std::string& header) const;

 private:
  std::vector<Reject> entries_;
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_IO_REJECT_LOG_H_
