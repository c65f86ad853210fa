// Exit codes of every d2tsc command (the BSD sysexits convention), and the
// boundary that turns any exception into a message and one of them.
//
//   0   success
//   64  usage: a bad option or option value (the message names it)
//   65  data error: a malformed input, or input that yields no result
//   66  an input file that cannot be opened
//   70  internal error: a bug; please report it with the message
//   71  out of memory or another system failure
//   73  an output that cannot be created (--out unusable)
//   74  an output write that failed (disk full, file size limit)
//   1   some of the work failed and the rest was written (evaluate, label)
#ifndef D2TSC_APPS_EXIT_CODES_H_
#define D2TSC_APPS_EXIT_CODES_H_

#include <functional>
#include <string>

namespace d2tsc {

enum ExitCode {
  kExitOk = 0,
  kExitPartial = 1,
  kExitUsage = 64,
  kExitDataError = 65,
  kExitNoInput = 66,
  kExitSoftware = 70,
  kExitOsError = 71,
  kExitCannotCreate = 73,
  kExitIoError = 74,
};

// Inside a catch block: the exit code of the exception being handled, and
// its message in *message.
int ExitCodeOfCurrentException(std::string* message);

// Runs `command` and returns its exit code; any exception that escapes is
// printed as "d2tsc NAME: message" and mapped to its code above.
int RunCommandGuarded(const std::string& name,
                      const std::function<int()>& command);

}  // namespace d2tsc

#endif  // D2TSC_APPS_EXIT_CODES_H_
