// OutputFile: a result file that is written whole or not at all. Writes go
// to a temporary name beside the target (NAME.partial); Commit() flushes,
// checks every write, syncs the data to disk and renames the file onto its
// name, so a reader never sees a truncated result under the result's name.
// A file not committed (an exception, a write error) is removed by the
// destructor; after a kill -9 only the .partial name can be left behind.
// A .csv's leading '#' lines (provenance, column meanings) are moved at the
// commit into its sidecar NAME.csv-metadata.json (csv_metadata.h), so the
// CSV itself is plain.
//
// OutputError: a file or directory the run cannot write (exit code 73 or
// 74, apps/exit_codes.h), naming the path and the system's reason.
#ifndef D2TSC_ESTIMATION_IO_OUTPUT_FILE_H_
#define D2TSC_ESTIMATION_IO_OUTPUT_FILE_H_

#include <fstream>
#include <stdexcept>
#include <string>

namespace d2tsc {

class OutputError : public std::runtime_error {
 public:
  // `create`: the path could not be created at all (not a failed write).
  OutputError(const std::string& path, const std::string& reason,
              bool create = false)
      : std::runtime_error(path + ": " + reason),
        path_(path),
        create_(create) {}
  const std::string& path() const { return path_; }
  bool create() const { return create_; }

 private:
  std::string path_;
  bool create_;
};

class OutputFile {
 public:
  // Opens PATH.partial; throws OutputError when it cannot be created.
  explicit OutputFile(std::string path);
  OutputFile(OutputFile&& other) noexcept;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();

  std::ostream& stream() { return out_; }
  template <typename T>
  OutputFile& operator<<(const T& v) {
    out_ << v;
    return *this;
  }
  // Flushes, checks, syncs and renames; throws OutputError on any failure
  // (the temporary file is removed).
  void Commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_, partial_;
  std::ofstream out_;
  bool committed_ = false;
};

// The temporary name OutputFile writes to before its commit.
std::string PartialPath(const std::string& path);

// `mode`: std::ios::app, as a resumed training run appends to its log
// (which is not a result written whole). Throws OutputError.
std::ofstream OpenOutputFile(const std::string& path,
                             std::ios::openmode mode = std::ios::out |
                                                       std::ios::trunc);

// Flushes a stream from OpenOutputFile and throws OutputError naming `path`
// if any write to it failed (an appended log has no commit of its own).
void CheckOutputStream(std::ostream& out, const std::string& path);

// Creates `dir` (and parents) and checks that a file can be written in it,
// before any work is done; throws OutputError naming it and the reason.
void PrepareOutputDirectory(const std::string& dir);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_IO_OUTPUT_FILE_H_
