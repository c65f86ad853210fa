#include "apps/program_options_util.h"

#include <cstdint>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "apps/commands.h"
#include "apps/exit_codes.h"

namespace d2tsc {

std::vector<std::string> EffectiveOptions(
    const boost::program_options::variables_map& vm,
    const std::set<std::string>& skip) {
  std::vector<std::string> out;
  for (const auto& [name, value] : vm) {
    if (skip.count(name)) continue;
    const boost::any& a = value.value();
    std::ostringstream s;
    s << "--" << name;
    if (const auto* v = boost::any_cast<int>(&a))
      s << ' ' << *v;
    else if (const auto* v = boost::any_cast<double>(&a))
      s << ' ' << *v;
    else if (const auto* v = boost::any_cast<std::uint64_t>(&a))
      s << ' ' << *v;
    else if (const auto* v = boost::any_cast<std::string>(&a))
      s << ' ' << *v;
    else if (const auto* v = boost::any_cast<bool>(&a))
      s << ' ' << (*v ? "true" : "false");
    else if (const auto* v = boost::any_cast<std::vector<std::string>>(&a)) {
      // A repeated option (validate's --estimates DIR --estimates DIR): one
      // entry per value, in order, so the run can be redone from its record.
      for (const std::string& e : *v) out.push_back(s.str() + ' ' + e);
      continue;
    }
    out.push_back(s.str());
  }
  return out;
}

bool ParseCommandLine(const std::string& command,
                      const boost::program_options::options_description& all,
                      const std::vector<std::string>& args,
                      boost::program_options::variables_map* vm,
                      const std::function<void()>& check, int* exit_code) {
  namespace po = boost::program_options;
  try {
    po::store(po::command_line_parser(args).options(all).run(), *vm);
    if (vm->count("help")) {
      std::cout << all << "\n";
      *exit_code = 0;
      return false;
    }
    po::notify(*vm);
    if (check) check();
  } catch (const std::exception& e) {
    std::cerr << "d2tsc " << command << ": " << e.what() << "\n\n"
              << all << "\n";
    *exit_code = kExitUsage;
    return false;
  }
  return true;
}

std::string ProvenanceHeader(const std::string& command,
                             const std::vector<std::string>& args) {
  std::string h =
      "# d2tsc " + std::string(D2TSC_VERSION) + " " + command + "\n# options:";
  for (const std::string& a : args) h += " " + a;
  return h + "\n";
}

boost::program_options::typed_value<double>* DefaultedValue(double* field) {
  return DoubleValue(field, *field);
}

boost::program_options::typed_value<double>* DoubleValue(double* field,
                                                         double fallback) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", fallback);
  return boost::program_options::value(field)->default_value(fallback, text);
}

boost::program_options::typed_value<bool>* DefaultedValue(bool* field) {
  return boost::program_options::value(field)->default_value(
      *field, *field ? "true" : "false");
}

}  // namespace d2tsc
