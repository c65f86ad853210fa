// d2tsc label: the batch labeller of many intersection-days (shards), in one
// process or across the ranks of an MPI job, resumable shard by shard.
#include <unistd.h>

#include <algorithm>
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include "apps/commands.h"
#include "apps/detector_inputs.h"
#include "apps/exit_codes.h"
#include "apps/infer_run.h"
#include "apps/infer_settings.h"
#include "apps/label_manifest.h"
#include "apps/mpi_shard_schedule.h"
#include "apps/program_options_util.h"
#include "apps/progress_bar.h"
#include "apps/shard_schedule.h"
#include "estimation/io/csv_field.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "estimation/io/run_record.h"

namespace po = boost::program_options;

namespace d2tsc {
namespace {

// The options of the shard's equivalent `d2tsc infer` run, in infer's order
// (by name), so its outputs and run.json are infer's.
std::vector<std::string> ShardOptions(const std::vector<std::string>& common,
                                      const LabelShard& s) {
  std::vector<std::string> o = common;
  for (const auto& [name, value] : {std::pair<const char*, const std::string&>{
                                        "intersection", s.intersection},
                                    {"counts", s.counts},
                                    {"flows", s.flows},
                                    {"timing", s.timing},
                                    {"fd", s.fd},
                                    {"out", s.out}})
    o.push_back(std::string("--") + name + " " + value);
  // ' ' sorts before every character of an option name.
  std::sort(o.begin(), o.end());
  return o;
}

// A shard's outcome from the counts its run.json records (or, for a shard
// just fitted, has just recorded).
ShardOutcome FromSummary(int shard, ShardOutcome::Status status,
                         const std::map<std::string, double>& summary) {
  ShardOutcome o;
  o.shard = shard;
  o.status = status;
  auto Get = [&](const char* key) {
    const auto it = summary.find(key);
    return it == summary.end() ? 0L : static_cast<long>(it->second);
  };
  o.rows_read = Get("rows_read");
  o.rows_kept = Get("rows_kept");
  o.rows_rejected = Get("rows_rejected");
  o.lane_cycles = Get("lane_cycles");
  o.fitted = Get("fitted");
  return o;
}

std::string Table(const std::vector<LabelShard>& shards,
                  const std::vector<ShardOutcome>& outcomes) {
  std::ostringstream s;
  s << "line  status   rank  seconds  rows_read =   kept + rejected  "
       "lane_cycles  fitted  out\n";
  for (const ShardOutcome& o : outcomes) {
    char row[160];
    std::snprintf(row, sizeof row,
                  "%4d  %-7s  %4d  %7.1f  %9ld = %6ld + %8ld  %11ld  %6ld  ",
                  shards[o.shard].line, ShardOutcome::StatusName(o.status),
                  o.rank, o.seconds, o.rows_read, o.rows_kept, o.rows_rejected,
                  o.lane_cycles, o.fitted);
    s << row << shards[o.shard].out << "\n";
    if (!o.message.empty()) s << "      " << o.message << "\n";
  }
  return s.str();
}

void WriteSummaryCsv(const std::string& path, const std::string& header,
                     const std::vector<LabelShard>& shards,
                     const std::vector<ShardOutcome>& outcomes) {
  OutputFile out(path);
  out << header
      << "manifest_line,out,status,exit_code,rank,seconds,rows_read,rows_kept,"
         "rows_rejected,lane_cycles,fitted,message\n";
  for (const ShardOutcome& o : outcomes) {
    out << shards[o.shard].line << "," << CsvField(shards[o.shard].out) << ","
        << ShardOutcome::StatusName(o.status) << "," << o.exit_code << ","
        << o.rank << "," << o.seconds << "," << o.rows_read << ","
        << o.rows_kept << "," << o.rows_rejected << "," << o.lane_cycles << ","
        << o.fitted << "," << CsvField(o.message) << "\n";
  }
  out.Commit();
}

}  // namespace

int LabelCommand(const std::vector<std::string>& args) {
  InferSettings settings;
  DetectorInputs defaults;
  std::string manifest, summary_path, mpi = "auto";
  bool redo = false;
  po::options_description batch("Batch");
  batch.add_options()(
      "manifest", po::value(&manifest)->required(),
      "CSV with one shard (intersection-day) per row: intersection,counts,"
      "flows,timing,out[,fd]; relative paths are relative to the manifest")(
      "summary", po::value(&summary_path)->default_value(""),
      "also write the per-shard summary table to this CSV")(
      "redo", po::bool_switch(&redo),
      "refit every shard, even those whose out holds a complete run.json of "
      "the same options over the same inputs (by default they are skipped)")(
      "mpi", po::value(&mpi)->default_value("auto"),
      "auto: spread the shards over the ranks of an MPI job when started by "
      "mpirun or srun; on: require it; off: this process alone");
  po::options_description all(
      "d2tsc label: label many intersection-days, each as d2tsc infer "
      "would, resumably, in one process or with mpirun\n\nusage: d2tsc label "
      "--manifest F [infer's options]\n       mpirun -n N d2tsc label "
      "--manifest F [options]");
  all.add_options()("help,h", "show this help");
  all.add(batch).add(settings.OutputOptions()).add(defaults.OverrideOptions());
  for (const po::options_description& g : settings.FitOptions()) all.add(g);
  all.add(defaults.CheckOptions());

  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "label", all, args, &vm,
          [&] {
            settings.Finalize(vm);
            defaults.log.Validate();
            if (mpi != "auto" && mpi != "on" && mpi != "off")
              throw OptionError("mpi",
                                "must be auto, on or off (got '" + mpi + "')");
          },
          &exit_code))
    return exit_code;

  const std::vector<LabelShard> shards = ReadLabelManifest(manifest);
  const std::vector<int> order = LargestFirst(shards);
  if (!summary_path.empty())
    PrepareOutputDirectory(
        std::filesystem::path(summary_path).parent_path().empty()
            ? "."
            : std::filesystem::path(summary_path).parent_path().string());
  const std::vector<std::string> common =
      EffectiveOptions(vm, {"help", "manifest", "summary", "redo", "mpi"});

  std::unique_ptr<MpiWorld> world;
  if (mpi == "on" || (mpi == "auto" && LaunchedByMpi() && MpiAvailable()))
    world = std::make_unique<MpiWorld>();
  const bool coordinator = !world || world->rank() == 0;
  // Ranks on one machine share its cores.
  if (world && settings.options.threads == 0)
    settings.options.threads =
        std::max(1, static_cast<int>(std::thread::hardware_concurrency()) /
                        world->local_size());

  auto Run = [&](int i) {
    const LabelShard& shard = shards[i];
    const auto start = std::chrono::steady_clock::now();
    DetectorInputs in = defaults;
    in.intersection = shard.intersection;
    in.counts = shard.counts;
    in.flows = shard.flows;
    in.timing = shard.timing;
    in.fd = shard.fd;
    const std::vector<std::string> options = ShardOptions(common, shard);
    ShardOutcome o;
    try {
      std::string redo_reason = "--redo";
      if (!redo) {
        RecordedRun recorded;
        redo_reason = CheckRecordedRun(shard.out, "infer", options,
                                       InferInputs(settings, in),
                                       ResultNeutralOptions(), &recorded);
        if (redo_reason.empty())
          o = FromSummary(i, ShardOutcome::Status::kSkipped, recorded.summary);
      }
      if (!redo_reason.empty()) {
        const InferRunSummary s = RunInfer(settings, in, shard.out, options);
        o = FromSummary(i, ShardOutcome::Status::kDone, s.recorded);
        if (redo_reason != "no run.json") o.message = "redone: " + redo_reason;
      }
    } catch (...) {
      o.shard = i;
      o.status = ShardOutcome::Status::kFailed;
      o.exit_code = ExitCodeOfCurrentException(&o.message);
    }
    o.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    return o;
  };

  std::uintmax_t total_bytes = 0, done_bytes = 0;
  for (const LabelShard& s : shards) total_bytes += s.counts_bytes;
  ProgressBar bar("label", "shards");
  const auto start = std::chrono::steady_clock::now();
  int finished = 0;
  auto Observe = [&](const ShardOutcome& o) {
    ++finished;
    done_bytes += shards[o.shard].counts_bytes;
    if (o.status == ShardOutcome::Status::kFailed) {
      bar.Finish();
      std::cerr << "d2tsc label: shard on line " << shards[o.shard].line
                << " failed (exit " << o.exit_code << "): " << o.message
                << "\n";
    }
    const double fraction = total_bytes > 0
                                ? static_cast<double>(done_bytes) / total_bytes
                                : static_cast<double>(finished) / shards.size();
    bar.Update(finished, static_cast<int>(shards.size()), fraction);
    // A batch log (a cluster job's) has no bar: a line per shard instead.
    if (!bar.enabled()) {
      const double elapsed = std::chrono::duration<double>(
                                 std::chrono::steady_clock::now() - start)
                                 .count();
      const double eta =
          fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
      char line[96];
      std::snprintf(line, sizeof line,
                    " %s in %.1f s; elapsed %.1f min, ETA %.1f min\n",
                    ShardOutcome::StatusName(o.status), o.seconds,
                    elapsed / 60.0, eta / 60.0);
      std::cerr << "d2tsc label: [" << finished << "/" << shards.size() << "] "
                << shards[o.shard].out << line;
    }
  };
  std::vector<ShardOutcome> outcomes =
      world ? world->RunShards(order, Run, Observe)
            : RunShardsInProcess(order, Run, Observe);
  bar.Finish();
  if (!coordinator) return 0;

  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::sort(outcomes.begin(), outcomes.end(),
            [](const ShardOutcome& a, const ShardOutcome& b) {
              return a.shard < b.shard;
            });
  int done = 0, skipped = 0, failed = 0;
  long read = 0, kept = 0, rejected = 0, lane_cycles = 0, fitted = 0;
  for (const ShardOutcome& o : outcomes) {
    done += o.status == ShardOutcome::Status::kDone;
    skipped += o.status == ShardOutcome::Status::kSkipped;
    failed += o.status == ShardOutcome::Status::kFailed;
    read += o.rows_read;
    kept += o.rows_kept;
    rejected += o.rows_rejected;
    if (o.status == ShardOutcome::Status::kDone) {
      lane_cycles += o.lane_cycles;
      fitted += o.fitted;
    }
  }
  if (!summary_path.empty())
    WriteSummaryCsv(summary_path,
                    ProvenanceHeader("label", EffectiveOptions(vm, {"help"})),
                    shards, outcomes);
  std::cout << Table(shards, outcomes);
  char line[256];
  std::snprintf(line, sizeof line,
                "d2tsc label: shards %zu = done %d + skipped %d + failed %d; "
                "rows read %ld = kept %ld + rejected %ld; fitted %ld of %ld "
                "lane-cycles in %.1f s (%.0f per s) on %d process%s\n",
                shards.size(), done, skipped, failed, read, kept, rejected,
                fitted, lane_cycles, seconds,
                seconds > 0 ? fitted / seconds : 0.0, world ? world->size() : 1,
                world && world->size() > 1 ? "es" : "");
  std::cout << line;
  return failed > 0 ? kExitPartial : kExitOk;
}

}  // namespace d2tsc
