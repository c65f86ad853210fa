// CsvMetadata: the sidecar that carries what a CSV output says about itself
// (the provenance lines, the meaning and unit of each column), so the CSV
// is plain: pandas.read_csv and spreadsheets read it with their defaults.
// The sidecar of NAME.csv is NAME.csv-metadata.json, the W3C "CSV on the
// Web" convention: {"@context", "url", "notes": [every line as written],
// "tableSchema": {"columns": [{"name", "titles", "dc:description"}]}}, a
// column's description taken from a note "name: ..." (or "a, b: ...").
//
// The toolkit's writers keep composing their files with leading '#' lines;
// OutputFile moves them here when it commits a .csv, and appended logs
// write theirs when they start.
#ifndef D2TSC_ESTIMATION_IO_CSV_METADATA_H_
#define D2TSC_ESTIMATION_IO_CSV_METADATA_H_

#include <string>
#include <vector>

namespace d2tsc {

// NAME.csv -> NAME.csv-metadata.json.
std::string CsvMetadataPath(const std::string& csv_path);

// The sidecar's text for `csv_file_name` (its "url") with these notes
// (comment lines without their '#') and header columns.
std::string CsvMetadataJson(const std::string& csv_file_name,
                            const std::vector<std::string>& notes,
                            const std::vector<std::string>& columns);

// Writes the sidecar of `csv_path` from `comment_text` ('#' lines, as the
// writers compose them) and the CSV's header line; throws OutputError.
void WriteCsvMetadata(const std::string& csv_path,
                      const std::string& comment_text,
                      const std::string& header_line);

// Rewrites the file at `path` (a CSV not yet under its name) without its
// leading '#' lines and returns them, with their line ends; `header_line`
// gets the first line after them. Throws OutputError naming `name`.
std::string RemoveLeadingComments(const std::string& path,
                                  const std::string& name,
                                  std::string* header_line);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_IO_CSV_METADATA_H_
