// The d2tsc subcommands. Each takes the arguments after its name and returns
// the process exit code (0 success, 1 bad input, 2 bad usage).
#ifndef D2TSC_APPS_COMMANDS_H_
#define D2TSC_APPS_COMMANDS_H_

#include <string>
#include <vector>

namespace d2tsc {

int InferCommand(const std::vector<std::string>& args);
int LabelCommand(const std::vector<std::string>& args);
int SplitCommand(const std::vector<std::string>& args);
int SynthCommand(const std::vector<std::string>& args);
int ScenarioCommand(const std::vector<std::string>& args);
int RecordCommand(const std::vector<std::string>& args);
int SimulateCommand(const std::vector<std::string>& args);
int ValidateCommand(const std::vector<std::string>& args);
int ReportCommand(const std::vector<std::string>& args);
int CalibrateCommand(const std::vector<std::string>& args);
int DatasetCommand(const std::vector<std::string>& args);
int TrainCommand(const std::vector<std::string>& args);
int EvaluateCommand(const std::vector<std::string>& args);

// "# d2tsc <version> <command>\n# <arg> ...\n": the first lines of every
// output file, recording what produced it.
std::string ProvenanceHeader(const std::string& command,
                             const std::vector<std::string>& args);

}  // namespace d2tsc

#endif  // D2TSC_APPS_COMMANDS_H_
