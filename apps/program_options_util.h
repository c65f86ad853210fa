// Helpers shared by the subcommands' Boost.Program_options handling.
#ifndef D2TSC_APPS_PROGRAM_OPTIONS_UTIL_H_
#define D2TSC_APPS_PROGRAM_OPTIONS_UTIL_H_

#include <boost/program_options.hpp>
#include <set>
#include <string>
#include <vector>

namespace d2tsc {

// Every option's effective value (given or defaulted) as "--name value", in
// name order, for the provenance header.
std::vector<std::string> EffectiveOptions(
    const boost::program_options::variables_map& vm,
    const std::set<std::string>& skip);

}  // namespace d2tsc

#endif  // D2TSC_APPS_PROGRAM_OPTIONS_UTIL_H_
