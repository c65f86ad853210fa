// RunRecord: run.json, the completion record of one command's outputs
// directory, written last. It names the command, the toolkit version, the
// effective options, every input (bytes, CRC-32) and every output (bytes,
// lines, CRC-32), so a directory with run.json is a complete result and one
// without it is not.
//
// A run into a directory that holds an earlier result first removes that
// result's run.json and the files this command writes: a rerun replaces the
// earlier outputs, and a rerun that fails or is killed leaves no file that
// looks like a result (at most .partial names: estimation/io/output_file.h).
#ifndef D2TSC_ESTIMATION_IO_RUN_RECORD_H_
#define D2TSC_ESTIMATION_IO_RUN_RECORD_H_

#include <chrono>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace d2tsc {

// Size, line count and CRC-32 of a file; throws InputError when it cannot
// be read.
struct FileDigest {
  std::uintmax_t bytes = 0;
  std::uint64_t lines = 0;
  std::uint32_t crc32 = 0;
};
FileDigest DigestFile(const std::string& path);

class RunRecord {
 public:
  // Checks that `out_dir` can be written (PrepareOutputDirectory), then
  // removes run.json and the `outputs` (file names in out_dir) an earlier
  // run left there, with their .partial names.
  RunRecord(std::string command, std::string out_dir,
            std::vector<std::string> options, std::vector<std::string> outputs);

  void AddInput(const std::string& path);
  // A count the run wants on record (rows read, lane-cycles fitted), under
  // "summary" in run.json.
  void AddSummary(const std::string& key, double value);
  // Writes run.json (atomically) after checking every output exists; an
  // output given to the constructor but not written is listed as absent
  // (some are optional, gp_kernels.csv say).
  void Finish();

  static constexpr const char* kFileName = "run.json";

 private:
  std::string command_, out_dir_;
  std::vector<std::string> options_, outputs_, inputs_;
  std::map<std::string, double> summary_;
  std::chrono::system_clock::time_point started_;
};

// Options that do not change a run's outputs (the thread count: results
// are the same for any): left out of provenance headers, and ignored when a
// recorded run is compared with a new one.
const std::set<std::string>& ResultNeutralOptions();
// `options` ("--name value" each) without those whose name is in `names`.
std::vector<std::string> WithoutOptions(const std::vector<std::string>& options,
                                        const std::set<std::string>& names);

// What a complete run.json in a directory records, as read back.
struct RecordedRun {
  std::vector<std::string> options;
  std::map<std::string, double> summary;
};

// What the complete run.json of `command` in `out_dir` records; throws
// InputError naming run.json when there is none, it is of another command
// or version, or it cannot be read.
RecordedRun ReadRecordedRun(const std::string& out_dir,
                            const std::string& command);

// Checks that `out_dir` holds the complete result of `command` run with
// `options` (options whose name is in `ignored`, --threads say, may differ)
// over `inputs` as they are now, and that every output it lists is still
// the file it wrote (bytes and CRC-32). Returns the empty string when it
// does, and otherwise why not ("no run.json", "options differ: ...", "input
// changed: ..."); *run gets what run.json recorded.
std::string CheckRecordedRun(const std::string& out_dir,
                             const std::string& command,
                             const std::vector<std::string>& options,
                             const std::vector<std::string>& inputs,
                             const std::set<std::string>& ignored,
                             RecordedRun* run);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_IO_RUN_RECORD_H_
