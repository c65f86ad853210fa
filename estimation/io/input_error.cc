#include "estimation/io/input_error.h"

#include <cstdio>

namespace d2tsc {
namespace {

// The offending value as the user can read it: control bytes escaped, and
// cut to a readable length (a whole 8 MiB field is no help).
std::string Printable(const std::string& v) {
  constexpr size_t kMax = 80;
  std::string out;
  for (size_t i = 0; i < v.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(v[i]);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (v.size() > kMax)
    out += "... (" + std::to_string(v.size()) + " bytes in all)";
  return out;
}

std::string Format(const std::string& file, int line, const std::string& column,
                   const std::string& value, const std::string& message) {
  std::string out = file;
  if (line > 0) out.append(":").append(std::to_string(line));
  if (!column.empty()) out.append(": column ").append(column);
  out.append(": ").append(message);
  if (!value.empty())
    out.append(" (value '").append(Printable(value)).append("')");
  return out;
}

}  // namespace

InputError::InputError(std::string file, int line, std::string column,
                       std::string value, const std::string& message)
    : std::runtime_error(Format(file, line, column, value, message)),
      file_(std::move(file)),
      line_(line),
      column_(std::move(column)),
      value_(std::move(value)) {}

}  // namespace d2tsc
