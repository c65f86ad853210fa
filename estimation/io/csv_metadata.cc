#include "estimation/io/csv_metadata.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "estimation/io/output_file.h"

namespace d2tsc {
namespace {

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

// A column name as the toolkit writes them: letters, digits, '_'.
bool IsColumnName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

// The header's column names (the toolkit's headers quote nothing).
std::vector<std::string> Columns(const std::string& header_line) {
  std::vector<std::string> columns;
  std::stringstream s(header_line);
  for (std::string c; std::getline(s, c, ',');) columns.push_back(Trim(c));
  return columns;
}

}  // namespace

std::string CsvMetadataPath(const std::string& csv_path) {
  return csv_path + "-metadata.json";
}

std::string CsvMetadataJson(const std::string& csv_file_name,
                            const std::vector<std::string>& notes,
                            const std::vector<std::string>& columns) {
  // "a, b: meaning" describes a and b; a note whose text before the colon
  // is not a list of names ("one row per (scope, group): ...") describes
  // none.
  std::map<std::string, std::string> described;
  for (const std::string& note : notes) {
    const std::size_t colon = note.find(": ");
    if (colon == std::string::npos) continue;
    std::stringstream names(note.substr(0, colon));
    const std::string text = Trim(note.substr(colon + 2));
    std::vector<std::string> list;
    for (std::string name; std::getline(names, name, ',');)
      list.push_back(Trim(name));
    if (!std::all_of(list.begin(), list.end(), IsColumnName)) continue;
    for (const std::string& name : list) described.emplace(name, text);
  }
  nlohmann::ordered_json j;
  j["@context"] = "http://www.w3.org/ns/csvw";
  j["url"] = csv_file_name;
  j["notes"] = notes;
  nlohmann::ordered_json schema = nlohmann::ordered_json::array();
  for (const std::string& c : columns) {
    nlohmann::ordered_json column = {{"name", c}, {"titles", c}};
    const auto it = described.find(c);
    if (it != described.end()) column["dc:description"] = it->second;
    schema.push_back(column);
  }
  j["tableSchema"] = {{"columns", schema}};
  return j.dump(2) + "\n";
}

void WriteCsvMetadata(const std::string& csv_path,
                      const std::string& comment_text,
                      const std::string& header_line) {
  std::vector<std::string> notes;
  std::stringstream lines(comment_text);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] != '#') continue;
    notes.push_back(Trim(line.substr(1)));
  }
  OutputFile out(CsvMetadataPath(csv_path));
  out << CsvMetadataJson(std::filesystem::path(csv_path).filename().string(),
                         notes, Columns(header_line));
  out.Commit();
}

std::string RemoveLeadingComments(const std::string& path,
                                  const std::string& name,
                                  std::string* header_line) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw OutputError(name, "cannot read back the written file");
  std::string comments, line;
  header_line->clear();
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') {
      comments += line + "\n";
      continue;
    }
    *header_line = line;
    break;
  }
  if (comments.empty()) return comments;
  const std::string plain = path + ".plain";
  {
    std::ofstream out(plain, std::ios::binary | std::ios::trunc);
    if (!in.eof()) {
      out << *header_line << "\n";
      // The rest as it is, with or without a last line end.
      if (in.peek() != std::char_traits<char>::eof()) out << in.rdbuf();
    } else if (!header_line->empty()) {
      out << *header_line;
    }
    out.flush();
    if (!out || in.bad()) {
      std::remove(plain.c_str());
      throw OutputError(name, "write failed (moving its comment lines)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(plain, path, ec);
  if (ec) throw OutputError(name, "cannot rename: " + ec.message());
  return comments;
}

}  // namespace d2tsc
