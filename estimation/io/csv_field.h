// CsvField: a text value as one CSV field (RFC 4180): quoted, with its
// quotes doubled, when it holds a comma, a quote or a line break, so
// CsvReader and spreadsheets read it back as it was.
#ifndef D2TSC_ESTIMATION_IO_CSV_FIELD_H_
#define D2TSC_ESTIMATION_IO_CSV_FIELD_H_

#include <string>
#include <string_view>

namespace d2tsc {

inline std::string CsvField(std::string_view text) {
  if (text.find_first_of(",\"\n\r") == std::string_view::npos)
    return std::string(text);
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + '"';
}

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_IO_CSV_FIELD_H_
