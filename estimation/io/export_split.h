// ExportSplit: a long field export (months of counts, flows and timing in
// three CSVs, gigabytes) cut into one shard per day for `d2tsc label`,
// reading each file once as a stream: memory holds a few numbers per day and
// a bounded set of open files, never the rows (the readers of `infer` hold a
// whole day; a day's shard is what they are sized for).
//
// A cycle belongs to the day its start falls in; a day's counts and flows
// also take the rows up to the end of its last cycle, which may run past
// midnight, so those few rows go to both days. Each day's rows are put in
// time order (stable: rows of one time keep the export's order), so an
// export sorted by lane or by day in any order cuts the same; their values
// are the export's (fields re-quoted per RFC 4180 where needed), and every
// check of `infer` then runs on each day's files. The headers are checked
// as infer checks them, and a time that is not a number is an InputError
// naming the export's file, line and column.
#ifndef D2TSC_ESTIMATION_IO_EXPORT_SPLIT_H_
#define D2TSC_ESTIMATION_IO_EXPORT_SPLIT_H_

#include <string>
#include <vector>

#include "estimation/io/intersection.h"

namespace d2tsc {

struct ExportSplitOptions {
  // Length of one shard, s.
  double day_s = 86400.0;
  // Shard k covers [origin_s + k day_s, origin_s + (k+1) day_s): 0 gives
  // UTC days for Unix times and the toolkit's own seconds of a day.
  double origin_s = 0.0;
  // Day files held open at once; others are reopened to append (an export
  // out of time order touches many days).
  int max_open_files = 64;
  void Validate() const;  // throws OptionError naming the field
};

struct ExportDay {
  long index = 0;    // k: the day starts at origin_s + k day_s
  std::string name;  // directory name, day_<k>
  long counts_rows = 0, flows_rows = 0, timing_rows = 0;
};

struct ExportSplitSummary {
  std::vector<ExportDay> days;                            // in time order
  long counts_rows = 0, flows_rows = 0, timing_rows = 0;  // read
  // Rows written to two days: before the previous day's last cycle ended.
  long shared_counts_rows = 0, shared_flows_rows = 0;
  std::string ToString() const;
};

// Writes out_dir/day_<k>/{counts,flows,timing}.csv, each whole or not at all
// (NAME.partial until every file is complete; then each is sorted, written
// and renamed). Memory holds one day's file at that last step. Throws
// InputError or OutputError.
ExportSplitSummary SplitExport(const Intersection& intersection,
                               const std::string& counts_path,
                               const std::string& flows_path,
                               const std::string& timing_path,
                               const std::string& out_dir,
                               const std::string& header,
                               const ExportSplitOptions& options);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_IO_EXPORT_SPLIT_H_
