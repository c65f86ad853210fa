// CsvReader: reads a comma-separated file with a header line, keeping line
// numbers so that every error can name file, line, column and value. Lines
// starting with '#' and blank lines are skipped. Fields may be quoted as in
// RFC 4180 (a quoted field may hold commas, doubled quotes and line breaks),
// as spreadsheet exports write them; spaces around unquoted fields are
// trimmed. A UTF-8 byte-order mark and CRLF line ends are accepted.
#ifndef D2TSC_ESTIMATION_IO_CSV_READER_H_
#define D2TSC_ESTIMATION_IO_CSV_READER_H_

#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace d2tsc {

class CsvReader {
 public:
  // Opens `path` and reads its header. Throws InputError when the file cannot
  // be opened or has no header.
  explicit CsvReader(const std::string& path);

  const std::vector<std::string>& header() const { return header_; }
  // Throws InputError unless the header is exactly `expected`.
  void RequireHeader(const std::vector<std::string>& expected) const;
  // Index of a header column; throws InputError if absent.
  int ColumnIndex(const std::string& name) const;
  bool HasColumn(const std::string& name) const;

  // Reads the next data row; false at end of file. Throws InputError when the
  // row has a different number of fields than the header.
  bool Next();
  // The line the current row starts on.
  int line() const { return record_line_; }
  const std::string& path() const { return path_; }
  std::string_view field(int i) const { return fields_[i]; }

  // Parses field i as a finite double; throws InputError (file, line, column,
  // value) when it is not a number.
  double Number(int i) const;
  // Like Number, but "nan" (as the toolkit writes for undefined values)
  // reads as NaN.
  double NumberOrNan(int i) const;
  std::string Text(int i) const { return std::string(fields_[i]); }

 private:
  std::string path_;
  std::ifstream in_;
  std::vector<std::string> header_;
  // Reads the next non-comment record into fields_; false at end of file.
  bool ReadRecord();
  // Splits a record with quotes into unquoted_; throws on an unterminated
  // quote.
  void SplitQuoted();

  std::string buffer_;
  std::string unquoted_;  // fields of a quoted record, back to back
  std::vector<std::string_view> fields_;
  int line_ = 0;         // lines read so far
  int record_line_ = 0;  // first line of the current record
  int header_line_ = 0;
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_IO_CSV_READER_H_
