// d2tsc split: a long field export cut into day shards and a manifest for
// d2tsc label, read as a stream (estimation/io/export_split.h).
#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>

#include "apps/commands.h"
#include "apps/program_options_util.h"
#include "estimation/io/csv_field.h"
#include "estimation/io/export_split.h"
#include "estimation/io/input_error.h"
#include "estimation/io/intersection.h"
#include "estimation/io/output_file.h"
#include "estimation/io/run_record.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace d2tsc {
namespace {

// Marks an --out whose day directories a split is writing: a split killed
// before its run.json leaves it, so a rerun knows the days are its own.
constexpr const char* kInProgress = "split.in_progress";

// An --out that holds day directories of something other than an earlier
// split is refused; an earlier split's (finished or killed) are removed, so
// no stale day is left beside the new manifest.
void ClearEarlierSplit(const std::string& out_dir) {
  std::vector<fs::path> days;
  for (const fs::directory_entry& e : fs::directory_iterator(out_dir))
    if (e.is_directory() && e.path().filename().string().rfind("day_", 0) == 0)
      days.push_back(e.path());
  if (!days.empty()) {
    std::ifstream record(out_dir + "/" + RunRecord::kFileName);
    const std::string text((std::istreambuf_iterator<char>(record)),
                           std::istreambuf_iterator<char>());
    if (text.find("\"command\": \"split\"") == std::string::npos &&
        !fs::exists(out_dir + "/" + kInProgress))
      throw OutputError(out_dir,
                        "holds day_* directories that d2tsc split did not "
                        "write; choose an empty --out",
                        true);
  }
  // The marker before anything is removed, and the manifest before the
  // run.json: a kill at any step leaves the days claimed and no manifest
  // without its run.json.
  {
    OutputFile marker(out_dir + "/" + kInProgress);
    marker << "d2tsc split is writing the day directories here\n";
    marker.Commit();
  }
  fs::remove(out_dir + "/manifest.csv");
  fs::remove(out_dir + "/" + RunRecord::kFileName);
  for (const fs::path& d : days) fs::remove_all(d);
}

}  // namespace

int SplitCommand(const std::vector<std::string>& args) {
  ExportSplitOptions o;
  std::string intersection, counts, flows, timing, fd, out_dir, labels;
  po::options_description io("Input and output");
  io.add_options()("intersection", po::value(&intersection)->required(),
                   "intersection.json (checked, and copied beside the "
                   "manifest)")(
      "counts", po::value(&counts)->required(),
      "CSV time_s,lane,count_veh of the whole export")(
      "flows", po::value(&flows)->required(),
      "CSV interval_start_s,lane,flow_veh of the whole export")(
      "timing", po::value(&timing)->required(),
      "CSV of every cycle of the whole export (infer's timing.csv)")(
      "fd", po::value(&fd)->default_value(""),
      "fd_lanes.json for every day (copied beside the manifest)")(
      "out", po::value(&out_dir)->required(),
      "output directory: day_<k>/{counts,flows,timing}.csv, manifest.csv "
      "for d2tsc label (last), intersection.json, run.json")(
      "labels", po::value(&labels)->default_value("labels"),
      "where the manifest sends each day's labels: LABELS/day_<k>, relative "
      "to --out");
  po::options_description days("Days");
  days.add_options()("day-s", DefaultedValue(&o.day_s),
                     "length of one shard, s")(
      "origin-s", DefaultedValue(&o.origin_s),
      "shard k starts at origin + k day-s (0: UTC midnights of Unix times)")(
      "max-open-files", DefaultedValue(&o.max_open_files),
      "day files open at once (an export out of time order reopens them)");
  po::options_description all(
      "d2tsc split: cut a long export into one shard per day and a manifest "
      "for d2tsc label, reading each file once as a stream\n\nusage: d2tsc "
      "split --intersection F --counts F --flows F --timing F --out DIR");
  all.add_options()("help,h", "show this help");
  all.add(io).add(days);
  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "split", all, args, &vm, [&] { o.Validate(); }, &exit_code))
    return exit_code;

  const std::vector<std::string> effective = EffectiveOptions(vm, {"help"});
  const std::string header = ProvenanceHeader("split", effective);
  PrepareOutputDirectory(out_dir);
  ClearEarlierSplit(out_dir);
  RunRecord run("split", out_dir, effective,
                {"intersection.json", "fd_lanes.json"});
  for (const std::string& p : {intersection, counts, flows, timing})
    run.AddInput(p);
  if (!fd.empty()) run.AddInput(fd);
  // A broken one stops the split, not each of N days.
  const Intersection x = ReadIntersection(intersection);
  if (!fd.empty() && !std::ifstream(fd))
    throw InputError(fd, 0, "", "", "cannot open file");
  const ExportSplitSummary s =
      SplitExport(x, counts, flows, timing, out_dir, header, o);
  auto Copy = [&](const std::string& from, const std::string& name) {
    std::ifstream in(from, std::ios::binary);
    if (!in) throw InputError(from, 0, "", "", "cannot open file");
    OutputFile out(out_dir + "/" + name);
    out.stream() << in.rdbuf();
    out.Commit();
  };
  // The day files first: a split that fails leaves nothing beside them.
  Copy(intersection, "intersection.json");
  if (!fd.empty()) Copy(fd, "fd_lanes.json");

  run.AddSummary("days", static_cast<double>(s.days.size()));
  run.AddSummary("counts_rows", static_cast<double>(s.counts_rows));
  run.AddSummary("flows_rows", static_cast<double>(s.flows_rows));
  run.AddSummary("timing_rows", static_cast<double>(s.timing_rows));
  run.AddSummary("shared_counts_rows",
                 static_cast<double>(s.shared_counts_rows));
  run.AddSummary("shared_flows_rows", static_cast<double>(s.shared_flows_rows));
  run.Finish();
  // The manifest after the run.json, so that a kill at any moment leaves no
  // manifest without it (a run.json without a manifest, its marker still
  // there, is a killed split that a rerun clears); a manifest that cannot
  // be written takes the run.json with it.
  try {
    OutputFile m(out_dir + "/manifest.csv");
    m << "intersection,counts,flows,timing,out" << (fd.empty() ? "" : ",fd")
      << "\n";
    for (const ExportDay& d : s.days) {
      m << "intersection.json," << CsvField(d.name + "/counts.csv") << ","
        << CsvField(d.name + "/flows.csv") << ","
        << CsvField(d.name + "/timing.csv") << ","
        << CsvField(labels + "/" + d.name);
      if (!fd.empty()) m << ",fd_lanes.json";
      m << "\n";
    }
    m.Commit();
  } catch (...) {
    std::error_code ec;
    fs::remove(out_dir + "/" + RunRecord::kFileName, ec);
    throw;
  }
  fs::remove(out_dir + "/" + kInProgress);
  std::cout << "d2tsc split: " << s.ToString() << "; manifest " << out_dir
            << "/manifest.csv\n";
  return 0;
}

}  // namespace d2tsc
