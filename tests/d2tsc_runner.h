// Helpers of the end-to-end tests: run the d2tsc binary and read files.
#ifndef D2TSC_TESTS_D2TSC_RUNNER_H_
#define D2TSC_TESTS_D2TSC_RUNNER_H_

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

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

// The input options of `d2tsc infer` for a directory holding
// intersection.json, counts.csv, flows.csv and timing.csv.
inline std::string InferInputs(const std::string& dir) {
  return "--intersection " + dir + "/intersection.json --counts " + dir +
         "/counts.csv --flows " + dir + "/flows.csv --timing " + dir +
         "/timing.csv";
}

}  // namespace d2tsc::testing

#endif  // D2TSC_TESTS_D2TSC_RUNNER_H_
