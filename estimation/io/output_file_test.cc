#include "estimation/io/output_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "estimation/io/csv_metadata.h"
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

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)),
                     std::istreambuf_iterator<char>());
}

// A CSV's '#' lines leave it for its sidecar; the rows stay as written, a
// last line without its end too, and a CSV without them gets no sidecar.
TEST(OutputFileTest, ACsvsCommentLinesMoveToItsSidecar) {
  const std::string dir = testing::ScratchDir();
  {
    OutputFile f(dir + "/a.csv");
    f << "# d2tsc 0.1.0 infer\n# options: --seed 3\n"
         "# lane, cycle_start_s: the lane-cycle\n# q: queue, m\n"
         "lane,cycle_start_s,q\nA,0,1.5\nB,5,2";
    f.Commit();
  }
  EXPECT_EQ(Slurp(dir + "/a.csv"), "lane,cycle_start_s,q\nA,0,1.5\nB,5,2");
  EXPECT_EQ(
      Slurp(dir + "/a.csv-metadata.json"),
      CsvMetadataJson("a.csv",
                      {"d2tsc 0.1.0 infer", "options: --seed 3",
                       "lane, cycle_start_s: the lane-cycle", "q: queue, m"},
                      {"lane", "cycle_start_s", "q"}));
  const std::string meta = Slurp(dir + "/a.csv-metadata.json");
  const nlohmann::json j = nlohmann::json::parse(meta);
  EXPECT_EQ(j["@context"], "http://www.w3.org/ns/csvw");
  const auto& columns = j["tableSchema"]["columns"];
  ASSERT_EQ(columns.size(), 3u);
  EXPECT_EQ(columns[0]["dc:description"], "the lane-cycle");
  EXPECT_EQ(columns[1]["dc:description"], "the lane-cycle");
  EXPECT_EQ(columns[2]["name"], "q");
  EXPECT_EQ(columns[2]["dc:description"], "queue, m");
  EXPECT_NE(meta.find("\"url\": \"a.csv\""), std::string::npos);
  {
    OutputFile f(dir + "/b.csv");
    f << "x\n1\n";
    f.Commit();
  }
  EXPECT_EQ(Slurp(dir + "/b.csv"), "x\n1\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/b.csv-metadata.json"));
  {
    OutputFile f(dir + "/c.json");  // not a CSV: kept as written
    f << "# not moved\n{}\n";
    f.Commit();
  }
  EXPECT_EQ(Slurp(dir + "/c.json"), "# not moved\n{}\n");
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".plain"), std::string::npos);
}

}  // namespace
}  // namespace d2tsc
