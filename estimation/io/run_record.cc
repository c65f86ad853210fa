#include "estimation/io/run_record.h"

#include <boost/crc.hpp>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <utility>

#include "estimation/io/csv_metadata.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "estimation/model/gp_kernels.h"

namespace d2tsc {
namespace {

std::string Iso8601(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string Hex(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", v);
  return buf;
}

}  // namespace

FileDigest DigestFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "", "cannot open file");
  boost::crc_32_type crc;
  FileDigest d;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    const std::streamsize n = in.gcount();
    if (n <= 0) break;
    crc.process_bytes(buf, static_cast<std::size_t>(n));
    d.bytes += static_cast<std::uintmax_t>(n);
    for (std::streamsize i = 0; i < n; ++i) d.lines += buf[i] == '\n';
  }
  if (in.bad()) throw InputError(path, 0, "", "", "read failed");
  d.crc32 = crc.checksum();
  return d;
}

RunRecord::RunRecord(std::string command, std::string out_dir,
                     std::vector<std::string> options,
                     std::vector<std::string> outputs)
    : command_(std::move(command)),
      out_dir_(std::move(out_dir)),
      options_(std::move(options)),
      outputs_(std::move(outputs)),
      started_(std::chrono::system_clock::now()) {
  PrepareOutputDirectory(out_dir_);
  std::vector<std::string> stale = outputs_;
  for (const std::string& name : outputs_)
    stale.push_back(CsvMetadataPath(name));
  stale.push_back(kFileName);
  for (const std::string& name : stale)
    for (const std::string& p :
         {out_dir_ + "/" + name, PartialPath(out_dir_ + "/" + name)}) {
      std::error_code ec;
      std::filesystem::remove(p, ec);
      if (ec)
        throw OutputError(
            p, "cannot remove the earlier run's file: " + ec.message());
    }
}

void RunRecord::AddInput(const std::string& path) { inputs_.push_back(path); }

void RunRecord::AddSummary(const std::string& key, double value) {
  summary_[key] = value;
}

void RunRecord::Finish() {
  nlohmann::json j;
  j["command"] = command_;
  j["version"] = D2TSC_VERSION;
  // Provenance only: the SIMD paths give the same bits (gp_kernels.h), so a
  // run finished on one kind of node stands for one on another.
  j["simd"] = gp_kernels::ActiveTarget();
  j["options"] = options_;
  j["started"] = Iso8601(started_);
  const auto now = std::chrono::system_clock::now();
  j["finished"] = Iso8601(now);
  j["seconds"] = std::chrono::duration<double>(now - started_).count();
  j["inputs"] = nlohmann::json::array();
  for (const std::string& p : inputs_) {
    const FileDigest d = DigestFile(p);
    j["inputs"].push_back(
        {{"path", p}, {"bytes", d.bytes}, {"crc32", Hex(d.crc32)}});
  }
  if (!summary_.empty()) j["summary"] = summary_;
  j["outputs"] = nlohmann::json::array();
  // A CSV's sidecar, where it has one, is an output too.
  std::vector<std::string> outputs;
  for (const std::string& name : outputs_) {
    outputs.push_back(name);
    if (std::filesystem::exists(out_dir_ + "/" + CsvMetadataPath(name)))
      outputs.push_back(CsvMetadataPath(name));
  }
  for (const std::string& name : outputs) {
    const std::string p = out_dir_ + "/" + name;
    if (!std::filesystem::exists(p)) {
      j["outputs"].push_back({{"file", name}, {"written", false}});
      continue;
    }
    const FileDigest d = DigestFile(p);
    j["outputs"].push_back({{"file", name},
                            {"written", true},
                            {"bytes", d.bytes},
                            {"lines", d.lines},
                            {"crc32", Hex(d.crc32)}});
  }
  OutputFile out(out_dir_ + "/" + kFileName);
  out << j.dump(2) << "\n";
  out.Commit();
}

namespace {

// "--name value" -> "name".
std::string OptionName(const std::string& option) {
  const std::size_t start = option.rfind("--", 0) == 0 ? 2 : 0;
  return option.substr(start, option.find(' ') - start);
}

}  // namespace

const std::set<std::string>& ResultNeutralOptions() {
  static const std::set<std::string> names = {"threads"};
  return names;
}

std::vector<std::string> WithoutOptions(const std::vector<std::string>& options,
                                        const std::set<std::string>& names) {
  std::vector<std::string> kept;
  for (const std::string& o : options)
    if (!names.count(OptionName(o))) kept.push_back(o);
  return kept;
}

RecordedRun ReadRecordedRun(const std::string& out_dir,
                            const std::string& command) {
  const std::string path = out_dir + "/" + RunRecord::kFileName;
  std::ifstream in(path);
  if (!in)
    throw InputError(
        path, 0, "", "",
        "no run.json: not the complete output of d2tsc " + command);
  RecordedRun run;
  try {
    nlohmann::json j;
    in >> j;
    const std::string recorded = j.at("command").get<std::string>();
    if (recorded != command)
      throw InputError(path, 0, "command", recorded,
                       "the output of d2tsc " + recorded + ", not " + command);
    const std::string version = j.at("version").get<std::string>();
    if (version != D2TSC_VERSION)
      throw InputError(path, 0, "version", version,
                       "written by another d2tsc version (this is " +
                           std::string(D2TSC_VERSION) + ")");
    run.options = j.at("options").get<std::vector<std::string>>();
    if (j.contains("summary"))
      run.summary = j["summary"].get<std::map<std::string, double>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, "", "", std::string("unreadable: ") + e.what());
  }
  return run;
}

std::string CheckRecordedRun(const std::string& out_dir,
                             const std::string& command,
                             const std::vector<std::string>& options,
                             const std::vector<std::string>& inputs,
                             const std::set<std::string>& ignored,
                             RecordedRun* run) {
  const std::string path = out_dir + "/" + RunRecord::kFileName;
  std::ifstream in(path);
  if (!in) return "no run.json";
  nlohmann::json j;
  try {
    in >> j;
    if (j.at("command").get<std::string>() != command)
      return "run.json is of d2tsc " + j.at("command").get<std::string>();
    if (j.at("version").get<std::string>() != D2TSC_VERSION)
      return "run.json is of version " + j.at("version").get<std::string>();
    run->options = j.at("options").get<std::vector<std::string>>();
    if (WithoutOptions(run->options, ignored) !=
        WithoutOptions(options, ignored))
      return "its options differ";
    const nlohmann::json& recorded_inputs = j.at("inputs");
    if (recorded_inputs.size() != inputs.size()) return "its inputs differ";
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const nlohmann::json& r = recorded_inputs[i];
      if (r.at("path").get<std::string>() != inputs[i])
        return "its inputs differ";
      if (!std::filesystem::exists(inputs[i]))
        return "input " + inputs[i] + " is missing";
      const FileDigest d = DigestFile(inputs[i]);
      if (r.at("bytes").get<std::uintmax_t>() != d.bytes ||
          r.at("crc32").get<std::string>() != Hex(d.crc32))
        return "input " + inputs[i] + " changed";
    }
    for (const nlohmann::json& o : j.at("outputs")) {
      if (!o.at("written").get<bool>()) continue;
      const std::string file = out_dir + "/" + o.at("file").get<std::string>();
      if (!std::filesystem::exists(file))
        return "output " + file + " is missing";
      const FileDigest d = DigestFile(file);
      if (o.at("bytes").get<std::uintmax_t>() != d.bytes ||
          o.at("crc32").get<std::string>() != Hex(d.crc32))
        return "output " + file + " changed";
    }
    run->summary.clear();
    if (j.contains("summary"))
      run->summary = j["summary"].get<std::map<std::string, double>>();
  } catch (const nlohmann::json::exception& e) {
    return std::string("run.json unreadable: ") + e.what();
  }
  return "";
}

}  // namespace d2tsc
