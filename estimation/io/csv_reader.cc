#include "estimation/io/csv_reader.h"

#include <charconv>
#include <cmath>

#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

std::vector<std::string_view> Split(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    size_t comma = line.find(',', start);
    std::string_view f = line.substr(start, comma - start);
    while (!f.empty() && (f.front() == ' ' || f.front() == '\t'))
      f.remove_prefix(1);
    while (!f.empty() && (f.back() == ' ' || f.back() == '\t'))
      f.remove_suffix(1);
    out.push_back(f);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

bool Skippable(const std::string& line) {
  for (char c : line) {
    if (c == '#') return true;
    if (c != ' ' && c != '\t') return false;
  }
  return true;
}

}  // namespace

CsvReader::CsvReader(const std::string& path) : path_(path), in_(path) {
  if (!in_) throw InputError(path, 0, "", "", "cannot open file");
  if (!ReadRecord())
    throw InputError(path, line_, "", "", "file has no header line");
  header_line_ = record_line_;
  for (std::string_view f : fields_) header_.emplace_back(f);
}

bool CsvReader::ReadRecord() {
  while (std::getline(in_, buffer_)) {
    ++line_;
    if (line_ == 1 && buffer_.rfind("\xEF\xBB\xBF", 0) == 0)
      buffer_.erase(0, 3);  // a UTF-8 byte-order mark
    if (!buffer_.empty() && buffer_.back() == '\r') buffer_.pop_back();
    if (Skippable(buffer_)) continue;
    record_line_ = line_;
    if (buffer_.find('"') == std::string::npos)
      fields_ = Split(buffer_);
    else
      SplitQuoted();
    return true;
  }
  return false;
}

void CsvReader::SplitQuoted() {
  // Offsets into unquoted_ first, views after: unquoted_ may reallocate.
  std::vector<std::pair<size_t, size_t>> spans;
  unquoted_.clear();
  size_t i = 0;
  while (true) {
    while (i < buffer_.size() && (buffer_[i] == ' ' || buffer_[i] == '\t')) ++i;
    const size_t begin = unquoted_.size();
    if (i < buffer_.size() && buffer_[i] == '"') {
      ++i;
      while (true) {
        if (i == buffer_.size()) {
          // The quoted field goes on over a line break.
          std::string next;
          if (!std::getline(in_, next))
            throw InputError(path_, record_line_, "", "",
                             "unterminated quoted field (a '\"' opened on "
                             "this line is never closed)");
          ++line_;
          if (!next.empty() && next.back() == '\r') next.pop_back();
          unquoted_ += '\n';
          buffer_ += '\n';
          buffer_ += next;
          ++i;
          continue;
        }
        if (buffer_[i] == '"') {
          if (i + 1 < buffer_.size() && buffer_[i + 1] == '"') {
            unquoted_ += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        unquoted_ += buffer_[i++];
      }
      spans.push_back({begin, unquoted_.size() - begin});
      while (i < buffer_.size() && buffer_[i] != ',') {
        if (buffer_[i] != ' ' && buffer_[i] != '\t')
          throw InputError(path_, record_line_, "", buffer_.substr(i, 20),
                           "text after a closing quote; a '\"' inside a "
                           "quoted field is written '\"\"'");
        ++i;
      }
    } else {
      const size_t comma = buffer_.find(',', i);
      std::string_view f(
          buffer_.data() + i,
          (comma == std::string::npos ? buffer_.size() : comma) - i);
      while (!f.empty() && (f.back() == ' ' || f.back() == '\t'))
        f.remove_suffix(1);
      unquoted_.append(f);
      spans.push_back({begin, f.size()});
      i = comma == std::string::npos ? buffer_.size() : comma;
    }
    if (i >= buffer_.size()) break;
    ++i;  // the comma
  }
  fields_.clear();
  for (const auto& [b, n] : spans)
    fields_.emplace_back(unquoted_.data() + b, n);
}

void CsvReader::RequireHeader(const std::vector<std::string>& expected) const {
  for (size_t i = 0; i < std::max(expected.size(), header_.size()); ++i) {
    const std::string got = i < header_.size() ? header_[i] : "";
    const std::string want = i < expected.size() ? expected[i] : "";
    if (got != want)
      throw InputError(
          path_, header_line_, std::to_string(i + 1), got,
          "header must be '" +
              [&] {
                std::string s;
                for (size_t j = 0; j < expected.size(); ++j)
                  s += (j ? "," : "") + expected[j];
                return s;
              }() +
              "'; column " + std::to_string(i + 1) + " should be '" + want +
              "'");
  }
}

bool CsvReader::HasColumn(const std::string& name) const {
  for (const std::string& h : header_)
    if (h == name) return true;
  return false;
}

int CsvReader::ColumnIndex(const std::string& name) const {
  for (size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return static_cast<int>(i);
  throw InputError(path_, header_line_, name, "",
                   "missing column '" + name + "' in the header");
}

bool CsvReader::Next() {
  if (!ReadRecord()) return false;
  if (fields_.size() != header_.size())
    throw InputError(path_, record_line_, "", buffer_,
                     "expected " + std::to_string(header_.size()) +
                         " fields, found " + std::to_string(fields_.size()));
  return true;
}

double CsvReader::Number(int i) const {
  std::string_view f = fields_[i];
  double v = 0.0;
  const char* end = f.data() + f.size();
  auto [ptr, ec] = std::from_chars(f.data(), end, v);
  if (f.empty() || ec != std::errc() || ptr != end || !std::isfinite(v))
    throw InputError(path_, record_line_, header_[i], std::string(f),
                     "expected a finite number");
  return v;
}

double CsvReader::NumberOrNan(int i) const {
  if (fields_[i] == "nan") return NAN;
  return Number(i);
}

}  // namespace d2tsc
