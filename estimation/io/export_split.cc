#include "estimation/io/export_split.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <list>
#include <map>
#include <memory>
#include <sstream>

#include "estimation/io/csv_field.h"
#include "estimation/io/csv_reader.h"
#include "estimation/io/detector_log.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"

namespace d2tsc {

void ExportSplitOptions::Validate() const {
  if (!(day_s >= 3600.0 && std::isfinite(day_s)))
    throw OptionError("day_s", "must be at least 3600 s");
  if (!std::isfinite(origin_s)) throw OptionError("origin_s", "must be finite");
  if (max_open_files < 3)
    throw OptionError("max_open_files", "must be at least 3");
}

std::string ExportSplitSummary::ToString() const {
  std::ostringstream s;
  s << "days " << days.size() << "; rows read counts " << counts_rows
    << ", flows " << flows_rows << ", timing " << timing_rows
    << "; rows written to two days: counts " << shared_counts_rows << ", flows "
    << shared_flows_rows;
  return s.str();
}

namespace {

enum Kind { kCounts = 0, kFlows = 1, kTiming = 2 };
const char* const kFileNames[] = {"counts.csv", "flows.csv", "timing.csv"};

// The day files of one split: each written to its .partial name through a
// bounded set of open streams, and renamed onto its name by Commit.
class DayFiles {
 public:
  DayFiles(std::string out_dir, std::string header, int max_open)
      : out_dir_(std::move(out_dir)),
        header_(std::move(header)),
        max_open_(max_open) {}
  ~DayFiles() {
    if (committed_) return;
    open_.clear();
    for (auto& [key, file] : files_) {
      file.stream.reset();
      std::error_code ec;
      std::filesystem::remove(file.partial, ec);
    }
  }

  std::string Dir(long day) const {
    char name[32];
    std::snprintf(name, sizeof name, "day_%05ld", day);
    return out_dir_ + "/" + name;
  }

  // Appends `row` (a line without its end) to the day's file of `kind`,
  // whose header line is `columns`.
  void Write(long day, Kind kind, const std::string& columns,
             const std::string& row) {
    std::ofstream& out = Stream(day, kind, columns);
    out << row << '\n';
  }

  // Closes every day file, then writes each in time order (the first
  // field) under its name.
  void Commit() {
    for (auto& [key, file] : files_) {
      if (!file.stream) continue;
      file.stream->flush();
      if (!*file.stream) throw OutputError(file.partial, "write failed");
      file.stream.reset();
    }
    open_.clear();
    for (auto& [key, file] : files_) {
      std::ifstream in(file.partial);
      std::string preamble, line;
      std::vector<std::pair<double, std::string>> rows;
      bool header = true;
      while (std::getline(in, line)) {
        if (header) {
          preamble += line + '\n';
          header = !line.empty() && line[0] == '#';
          continue;
        }
        rows.emplace_back(std::strtod(line.c_str(), nullptr), line);
      }
      if (in.bad()) throw OutputError(file.partial, "read back failed");
      in.close();
      std::stable_sort(
          rows.begin(), rows.end(),
          [](const auto& a, const auto& b) { return a.first < b.first; });
      OutputFile out(file.path);
      out << preamble;
      for (const auto& row : rows) out << row.second << '\n';
      out.Commit();
      std::filesystem::remove(file.partial);
    }
    committed_ = true;
  }

 private:
  using Key = std::pair<long, int>;
  struct File {
    std::string path, partial;
    std::unique_ptr<std::ofstream> stream;  // null while closed
    std::list<Key>::iterator lru;           // valid while open
  };

  std::ofstream& Stream(long day, Kind kind, const std::string& columns) {
    const Key key{day, kind};
    auto it = files_.find(key);
    if (it != files_.end() && it->second.stream) {
      open_.splice(open_.begin(), open_, it->second.lru);
      return *it->second.stream;
    }
    bool created = false;
    if (it == files_.end()) {
      const std::string dir = Dir(day);
      PrepareOutputDirectory(dir);
      File f;
      f.path = dir + "/" + kFileNames[kind];
      // Not PartialPath: OutputFile writes the sorted file there.
      f.partial = f.path + ".unsorted";
      it = files_.emplace(key, std::move(f)).first;
      created = true;
    }
    if (static_cast<int>(open_.size()) >= max_open_) {
      File& oldest = files_.at(open_.back());
      oldest.stream->flush();
      if (!*oldest.stream) throw OutputError(oldest.partial, "write failed");
      oldest.stream.reset();
      open_.pop_back();
    }
    File& f = it->second;
    f.stream = std::make_unique<std::ofstream>(
        f.partial, created ? std::ios::out | std::ios::trunc : std::ios::app);
    if (!*f.stream)
      throw OutputError(f.partial, "cannot create the file", true);
    if (created) *f.stream << header_ << columns << '\n';
    open_.push_front(key);
    f.lru = open_.begin();
    return *f.stream;
  }

  std::string out_dir_, header_;
  int max_open_;
  std::map<Key, File> files_;
  std::list<Key> open_;  // most recently written first
  bool committed_ = false;
};

// One record as a CSV line.
std::string Line(const CsvReader& csv, int fields) {
  std::string line;
  for (int i = 0; i < fields; ++i) {
    if (i > 0) line += ',';
    line += CsvField(csv.field(i));
  }
  return line;
}

std::string HeaderLine(const CsvReader& csv) {
  std::string line;
  for (std::size_t i = 0; i < csv.header().size(); ++i) {
    if (i > 0) line += ',';
    line += CsvField(csv.header()[i]);
  }
  return line;
}

}  // namespace

ExportSplitSummary SplitExport(const Intersection& intersection,
                               const std::string& counts_path,
                               const std::string& flows_path,
                               const std::string& timing_path,
                               const std::string& out_dir,
                               const std::string& header,
                               const ExportSplitOptions& options) {
  options.Validate();
  ExportSplitSummary summary;
  DayFiles files(out_dir, header, options.max_open_files);
  std::map<long, ExportDay> days;
  // End of the last cycle starting in each day: that day's data run to it.
  std::map<long, double> cycles_end;
  auto DayOf = [&](double t) {
    return static_cast<long>(
        std::floor((t - options.origin_s) / options.day_s));
  };
  auto Day = [&](long k) -> ExportDay& {
    ExportDay& d = days[k];
    d.index = k;
    return d;
  };

  {
    CsvReader csv(timing_path);
    const int phases = intersection.phases_per_cycle();
    csv.RequireHeader(
        TimingHeader(phases, csv.header() == TimingHeader(phases, true)));
    const int start = 0, length = 1;
    const std::string columns = HeaderLine(csv);
    const int fields = static_cast<int>(csv.header().size());
    while (csv.Next()) {
      ++summary.timing_rows;
      const double t = csv.Number(start);
      const long k = DayOf(t);
      ++Day(k).timing_rows;
      files.Write(k, kTiming, columns, Line(csv, fields));
      // A malformed length is infer's to reject; it cannot end a day.
      const double end = t + csv.NumberOrNan(length);
      if (std::isfinite(end)) {
        auto [it, inserted] = cycles_end.emplace(k, end);
        if (!inserted && end > it->second) it->second = end;
      }
    }
  }
  // Rows at t go to t's day, and also to the day before while its last
  // cycle runs.
  auto Route = [&](const std::string& path,
                   const std::vector<std::string>& header, Kind kind,
                   long* read, long* shared, long ExportDay::*rows) {
    CsvReader csv(path);
    csv.RequireHeader(header);
    const int time = 0;
    const std::string columns = HeaderLine(csv);
    const int fields = static_cast<int>(csv.header().size());
    while (csv.Next()) {
      ++*read;
      const double t = csv.Number(time);
      const long k = DayOf(t);
      const std::string line = Line(csv, fields);
      ++(Day(k).*rows);
      files.Write(k, kind, columns, line);
      const auto before = cycles_end.find(k - 1);
      if (before != cycles_end.end() && t < before->second) {
        ++(Day(k - 1).*rows);
        ++*shared;
        files.Write(k - 1, kind, columns, line);
      }
    }
  };
  Route(counts_path, CountsHeader(), kCounts, &summary.counts_rows,
        &summary.shared_counts_rows, &ExportDay::counts_rows);
  Route(flows_path, FlowsHeader(), kFlows, &summary.flows_rows,
        &summary.shared_flows_rows, &ExportDay::flows_rows);
  files.Commit();
  for (auto& [k, d] : days) {
    d.name = std::filesystem::path(files.Dir(k)).filename().string();
    summary.days.push_back(d);
  }
  return summary;
}

}  // namespace d2tsc
