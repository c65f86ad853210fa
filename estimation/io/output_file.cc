#include "estimation/io/output_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>

#include "estimation/io/csv_metadata.h"

namespace d2tsc {
namespace {

std::string Reason(int err) { return std::strerror(err); }

}  // namespace

std::string PartialPath(const std::string& path) { return path + ".partial"; }

OutputFile::OutputFile(std::string path)
    : path_(std::move(path)), partial_(PartialPath(path_)) {
  errno = 0;
  out_.open(partial_, std::ios::out | std::ios::trunc | std::ios::binary);
  if (!out_)
    throw OutputError(
        path_,
        "cannot create file" + (errno ? std::string(": ") + Reason(errno) : ""),
        true);
}

OutputFile::OutputFile(OutputFile&& o) noexcept
    : path_(std::move(o.path_)),
      partial_(std::move(o.partial_)),
      out_(std::move(o.out_)),
      committed_(o.committed_) {
  o.committed_ = true;  // the moved-from object owns nothing
}

OutputFile::~OutputFile() {
  if (committed_) return;
  out_.close();
  std::remove(partial_.c_str());
}

void OutputFile::Commit() {
  if (committed_) return;
  errno = 0;
  out_.flush();
  const bool wrote = static_cast<bool>(out_);
  const int write_errno = errno;
  out_.close();
  if (!wrote || out_.fail()) {
    std::remove(partial_.c_str());
    committed_ = true;
    throw OutputError(
        path_, "write failed" +
                   (write_errno ? ": " + Reason(write_errno) : std::string()));
  }
  // A CSV's own '#' lines go to its sidecar: the file stays plain CSV.
  const std::string csv = ".csv";
  if (path_.size() > csv.size() &&
      path_.compare(path_.size() - csv.size(), csv.size(), csv) == 0) {
    try {
      std::string header;
      const std::string comments =
          RemoveLeadingComments(partial_, path_, &header);
      if (!comments.empty()) WriteCsvMetadata(path_, comments, header);
    } catch (...) {
      std::remove(partial_.c_str());
      committed_ = true;
      throw;
    }
  }
  // The data on disk before the name: a crash after the rename cannot leave
  // a complete-looking name over missing blocks.
  const int fd = ::open(partial_.c_str(), O_RDONLY);
  const bool synced = fd >= 0 && ::fsync(fd) == 0;
  const int sync_errno = errno;
  if (fd >= 0) ::close(fd);
  if (!synced || std::rename(partial_.c_str(), path_.c_str()) != 0) {
    const int err = synced ? errno : sync_errno;
    std::remove(partial_.c_str());
    committed_ = true;
    throw OutputError(path_, (synced ? "cannot rename into place: "
                                     : "cannot sync to disk: ") +
                                 Reason(err));
  }
  committed_ = true;
}

std::ofstream OpenOutputFile(const std::string& path, std::ios::openmode mode) {
  errno = 0;
  std::ofstream out(path, mode | std::ios::out);
  if (!out)
    throw OutputError(
        path,
        "cannot write file" + (errno ? std::string(": ") + Reason(errno) : ""),
        true);
  return out;
}

void CheckOutputStream(std::ostream& out, const std::string& path) {
  errno = 0;
  out.flush();
  if (!out)
    throw OutputError(
        path, "write failed" + (errno ? ": " + Reason(errno) : std::string()));
}

void PrepareOutputDirectory(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw OutputError(dir, "cannot create directory: " + ec.message(), true);
  if (!fs::is_directory(dir, ec))
    throw OutputError(dir, "is not a directory", true);
  const std::string probe = dir + "/.d2tsc_write_probe";
  errno = 0;
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0)
    throw OutputError(dir, "cannot write in directory: " + Reason(errno), true);
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace d2tsc
