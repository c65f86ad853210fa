// Helpers of the end-to-end tests: run the d2tsc binary and read files.
#ifndef D2TSC_TESTS_D2TSC_RUNNER_H_
#define D2TSC_TESTS_D2TSC_RUNNER_H_

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace d2tsc::testing {

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `d2tsc ARGS` with stdout and stderr to `log`; returns the exit code.
inline int RunD2tsc(const std::string& args, const std::string& log) {
  const std::string cmd =
      std::string(D2TSC_BINARY) + " " + args + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs a shell command line (ulimits, traps) with stdout and stderr to
// `log`; returns its exit code.
inline int RunShell(const std::string& cmd, const std::string& log) {
  const int status =
      std::system(("( " + cmd + " ) > " + log + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The input options of `d2tsc infer` for a directory holding
// intersection.json, counts.csv, flows.csv and timing.csv.
inline std::string InferInputs(const std::string& dir) {
  return "--intersection " + dir + "/intersection.json --counts " + dir +
         "/counts.csv --flows " + dir + "/flows.csv --timing " + dir +
         "/timing.csv";
}

// `d2tsc infer` on a recording (REC/est) and `d2tsc validate` of it against
// the recording's truth (REC/val), logs in `log_dir`; each must exit 0, and
// every fitted lane-cycle must find its truth row. Callers check
// HasFatalFailure().
inline void InferAndValidateRecording(const std::string& rec,
                                      const std::string& log_dir) {
  ASSERT_EQ(RunD2tsc("infer " + InferInputs(rec) + " --out " + rec + "/est",
                     log_dir + "/infer.log"),
            0)
      << Slurp(log_dir + "/infer.log");
  ASSERT_EQ(RunD2tsc("validate --estimates " + rec + "/est --truth " + rec +
                         " --out " + rec + "/val",
                     log_dir + "/validate.log"),
            0)
      << Slurp(log_dir + "/validate.log");
  EXPECT_NE(Slurp(log_dir + "/validate.log").find("(without truth 0)"),
            std::string::npos)
      << Slurp(log_dir + "/validate.log");
}

// Fields of a CSV line (the toolkit writes no quoted fields).
inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream s(line);
  for (std::string x; std::getline(s, x, ',');) f.push_back(x);
  return f;
}

// Rows of a CSV without its '#' lines and header.
inline std::vector<std::vector<std::string>> Rows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> out;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    out.push_back(SplitCsvLine(line));
  }
  return out;
}

// Rows of a CSV as column name -> value.
inline std::vector<std::map<std::string, std::string>> Records(
    const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> f = SplitCsvLine(line);
    if (header.empty()) {
      header = f;
      continue;
    }
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < f.size(); ++i)
      row[header[i]] = f[i];
    rows.push_back(row);
  }
  return rows;
}

// Checks that every cycle of a timing.csv from the SUMO scenario is a
// feasible plan: cycle within [60, 180] s, greens of at least 10 s, and the
// four greens plus 5 s of yellow and all-red each adding up to the cycle.
// Returns the rows.
inline std::vector<std::vector<std::string>> ExpectFeasibleScenarioPlans(
    const std::string& timing_csv) {
  const auto rows = Rows(timing_csv);
  EXPECT_GT(rows.size(), 15u) << timing_csv;
  for (const auto& r : rows) {
    const double cycle = std::stod(r[1]);
    EXPECT_GE(cycle, 60);
    EXPECT_LE(cycle, 180);
    double total = 0;
    for (int p = 3; p < 7; ++p) {
      EXPECT_GE(std::stod(r[p]), 10);
      total += std::stod(r[p]) + 5;  // yellow 3 s + all-red 2 s
    }
    EXPECT_DOUBLE_EQ(total, cycle);
  }
  return rows;
}

// Reads every CSV in `dirs` (not below them) with pandas.read_csv's
// defaults, as an engineer's notebook would: each must parse, with no '#'
// column, and with the columns its sidecar (NAME.csv-metadata.json) lists.
// Returns the script's report; `*ok` is false on any failure or no CSV.
inline std::string PandasReadsEveryCsv(const std::vector<std::string>& dirs,
                                       const std::string& scratch, bool* ok) {
  const std::string script = scratch + "/read_every_csv.py";
  std::ofstream(script) << R"(import glob, json, os, sys
import pandas as pd
bad = n = 0
for d in sys.argv[1:]:
    for p in sorted(glob.glob(os.path.join(d, '*.csv'))):
        n += 1
        try:
            df = pd.read_csv(p)
        except Exception as e:
            print('cannot read', p, e)
            bad += 1
            continue
        if any(str(c).startswith('#') for c in df.columns):
            print('comment line read as a header', p)
            bad += 1
        meta = p + '-metadata.json'
        if os.path.exists(meta):
            cols = [c['name'] for c in json.load(open(meta))['tableSchema']['columns']]
            if list(df.columns) != cols:
                print('columns differ from the sidecar', p)
                bad += 1
print('read', n, 'csv files,', bad, 'failed')
sys.exit(1 if bad or n == 0 else 0)
)";
  // -I: not the script's directory on sys.path (a "pandas" folder there would
  // shadow the module).
  // Debian's python3, where setup.sh installs python3-pandas.
  std::string cmd = "/usr/bin/python3 -I " + script;
  for (const std::string& d : dirs) cmd += " " + d;
  const std::string log = scratch + "/read_every_csv.log";
  const int status = std::system((cmd + " > " + log + " 2>&1").c_str());
  *ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return Slurp(log);
}

}  // namespace d2tsc::testing

#endif  // D2TSC_TESTS_D2TSC_RUNNER_H_
