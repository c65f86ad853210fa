// Helpers shared by the subcommands' Boost.Program_options handling.
#ifndef D2TSC_APPS_PROGRAM_OPTIONS_UTIL_H_
#define D2TSC_APPS_PROGRAM_OPTIONS_UTIL_H_

#include <boost/program_options.hpp>
#include <functional>
#include <set>
#include <string>
#include <vector>

namespace d2tsc {

// Every option's effective value (given or defaulted) as "--name value", in
// name order, for the provenance header.
std::vector<std::string> EffectiveOptions(
    const boost::program_options::variables_map& vm,
    const std::set<std::string>& skip);

// Parses a subcommand's arguments into `vm`, then runs `check` (the Options
// validity checks). On --help prints the help and sets *exit_code = 0; on
// any error prints it with the help and sets *exit_code = 2. Returns true
// when the command should go on.
bool ParseCommandLine(const std::string& command,
                      const boost::program_options::options_description& all,
                      const std::vector<std::string>& args,
                      boost::program_options::variables_map* vm,
                      const std::function<void()>& check, int* exit_code);

// An option bound to `field` whose default is the field's own value, as
// the Options struct initialised it, so the help cannot disagree with the
// library. A double's default prints as %.6g, not its binary expansion.
template <typename T>
boost::program_options::typed_value<T>* DefaultedValue(T* field) {
  return boost::program_options::value(field)->default_value(*field);
}
boost::program_options::typed_value<double>* DefaultedValue(double* field);
// An option bound to a double with a default of its own, printed as %.6g.
boost::program_options::typed_value<double>* DoubleValue(double* field,
                                                         double fallback);
// A bool's default prints as true or false.
boost::program_options::typed_value<bool>* DefaultedValue(bool* field);

}  // namespace d2tsc

#endif  // D2TSC_APPS_PROGRAM_OPTIONS_UTIL_H_
