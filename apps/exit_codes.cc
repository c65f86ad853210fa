#include "apps/exit_codes.h"

#include <filesystem>
#include <iostream>
#include <new>

#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"

namespace d2tsc {

int ExitCodeOfCurrentException(std::string* message) {
  try {
    throw;
  } catch (const OptionError& e) {
    *message = e.what();
    return kExitUsage;
  } catch (const InputError& e) {
    *message = e.what();
    const bool unopened =
        e.line() == 0 &&
        std::string(e.what()).find("cannot open") != std::string::npos;
    return unopened ? kExitNoInput : kExitDataError;
  } catch (const OutputError& e) {
    *message = e.what();
    return e.create() ? kExitCannotCreate : kExitIoError;
  } catch (const std::filesystem::filesystem_error& e) {
    *message = e.what();
    return kExitCannotCreate;
  } catch (const std::bad_alloc&) {
    *message = "out of memory";
    return kExitOsError;
  } catch (const std::exception& e) {
    *message = std::string("internal error: ") + e.what();
    return kExitSoftware;
  } catch (...) {
    *message = "internal error: unknown exception";
    return kExitSoftware;
  }
}

int RunCommandGuarded(const std::string& name,
                      const std::function<int()>& command) {
  try {
    return command();
  } catch (...) {
    std::string message;
    const int code = ExitCodeOfCurrentException(&message);
    std::cerr << "d2tsc " << name << ": " << message << "\n";
    return code;
  }
}

}  // namespace d2tsc
