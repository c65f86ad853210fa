#include "apps/exit_codes.h"

#include <filesystem>
#include <iostream>
#include <new>

#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"

namespace d2tsc {

int RunCommandGuarded(const std::string& name,
                      const std::function<int()>& command) {
  const std::string prefix = "d2tsc " + name + ": ";
  try {
    return command();
  } catch (const OptionError& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitUsage;
  } catch (const InputError& e) {
    std::cerr << prefix << e.what() << "\n";
    const bool unopened =
        e.line() == 0 &&
        std::string(e.what()).find("cannot open") != std::string::npos;
    return unopened ? kExitNoInput : kExitDataError;
  } catch (const OutputError& e) {
    std::cerr << prefix << e.what() << "\n";
    return e.create() ? kExitCannotCreate : kExitIoError;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitCannotCreate;
  } catch (const std::bad_alloc&) {
    std::cerr << prefix << "out of memory\n";
    return kExitOsError;
  } catch (const std::exception& e) {
    std::cerr << prefix << "internal error: " << e.what() << "\n";
    return kExitSoftware;
  } catch (...) {
    std::cerr << prefix << "internal error: unknown exception\n";
    return kExitSoftware;
  }
}

}  // namespace d2tsc
