#include "estimation/io/output_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "estimation/io/test_files.h"

namespace d2tsc {
namespace {

// An appended log has no commit: its writes are checked where the command
// stops to save, and a full disk is an OutputError naming the file.
TEST(OutputFileTest, AFailedLogWriteIsAnOutputError) {
  std::ofstream full = OpenOutputFile("/dev/full");
  full << std::string(1 << 16, 'x');
  try {
    CheckOutputStream(full, "train_log.csv");
    FAIL() << "no error from a write to /dev/full";
  } catch (const OutputError& e) {
    EXPECT_EQ(e.path(), "train_log.csv");
    EXPECT_NE(std::string(e.what()).find("write failed"), std::string::npos)
        << e.what();
  }
  const std::string path = testing::ScratchDir() + "/log.csv";
  std::ofstream fine = OpenOutputFile(path);
  fine << "step\n1\n";
  EXPECT_NO_THROW(CheckOutputStream(fine, path));
}

// A result not committed leaves nothing under its name or its .partial.
TEST(OutputFileTest, AnUncommittedFileLeavesNothing) {
  const std::string path = testing::ScratchDir() + "/result.csv";
  {
    OutputFile f(path);
    f << "a,b\n1,2\n";
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(PartialPath(path)));
  {
    OutputFile f(path);
    f << "a,b\n1,2\n";
    f.Commit();
  }
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(PartialPath(path)));
}

}  // namespace
}  // namespace d2tsc
