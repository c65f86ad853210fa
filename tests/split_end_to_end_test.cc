// End-to-end: a long export cut into day shards (d2tsc split) and labelled
// by d2tsc label. Shards of an hour (--day-s 3600) keep the runs short;
// the cutting is the same for days.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "tests/d2tsc_runner.h"

namespace d2tsc {
namespace {

namespace fs = std::filesystem;
using testing::InferInputs;
using testing::Records;
using testing::Rows;
using testing::RunD2tsc;
using testing::RunShell;
using testing::Slurp;

class SplitEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(fs::temp_directory_path() /
                           ("d2tsc_split_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    // 2.5 h from 00:30: shards 0 and 2 are half hours, 1 a whole one.
    ASSERT_EQ(RunD2tsc("synth --out " + *dir_ +
                           "/export --hours 2.5 --start 1800 --seed 5",
                       *dir_ + "/synth.log"),
              0)
        << Slurp(*dir_ + "/synth.log");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static int Split(const std::string& in, const std::string& out,
                   const std::string& extra = "") {
    return RunD2tsc(
        "split " + InferInputs(in) + " --day-s 3600 --out " + out + " " + extra,
        out + ".log");
  }
  static std::string* dir_;
};
std::string* SplitEndToEnd::dir_ = nullptr;

TEST_F(SplitEndToEnd, EveryRowLandsInItsDayAndTheDaysLabel) {
  const std::string out = *dir_ + "/split";
  ASSERT_EQ(Split(*dir_ + "/export", out), 0) << Slurp(out + ".log");
  const auto manifest = Records(out + "/manifest.csv");
  ASSERT_EQ(manifest.size(), 3u);
  const nlohmann::json run = nlohmann::json::parse(Slurp(out + "/run.json"));
  const long read = run["summary"]["counts_rows"].get<long>();
  const long shared = run["summary"]["shared_counts_rows"].get<long>();
  EXPECT_EQ(read, static_cast<long>(Rows(*dir_ + "/export/counts.csv").size()));
  // 110-s cycles run past every full hour.
  EXPECT_GT(shared, 0);
  long written = 0, cycles = 0;
  for (std::size_t k = 0; k < manifest.size(); ++k) {
    EXPECT_EQ(manifest[k].at("out"), "labels/day_0000" + std::to_string(k));
    const double begin = 3600.0 * k, end = begin + 3600.0;
    double last_end = begin;
    for (const auto& row : Rows(out + "/" + manifest[k].at("timing"))) {
      const double start = std::stod(row[0]);
      EXPECT_GE(start, begin);
      EXPECT_LT(start, end);
      last_end = std::max(last_end, start + std::stod(row[1]));
      ++cycles;
    }
    for (const auto& row : Rows(out + "/" + manifest[k].at("counts"))) {
      const double t = std::stod(row[0]);
      EXPECT_TRUE(t >= begin && (t < end || t < last_end)) << k << " " << t;
      ++written;
    }
  }
  EXPECT_EQ(written, read + shared);
  EXPECT_EQ(cycles,
            static_cast<long>(Rows(*dir_ + "/export/timing.csv").size()));

  const std::string log = *dir_ + "/label.log";
  ASSERT_EQ(
      RunD2tsc("label --manifest " + out + "/manifest.csv --threads 2", log), 0)
      << Slurp(log);
  EXPECT_NE(Slurp(log).find("shards 3 = done 3 + skipped 0 + failed 0"),
            std::string::npos)
      << Slurp(log);
  for (const auto& m : manifest)
    EXPECT_TRUE(fs::exists(out + "/" + m.at("out") + "/run.json"));
}

// Rows out of time order, across many days, cut into the same day files;
// with three open files at most, every day's files are closed and reopened.
TEST_F(SplitEndToEnd, AnExportOutOfTimeOrderGivesTheSameDays) {
  const std::string sorted = *dir_ + "/sorted";
  ASSERT_EQ(Split(*dir_ + "/export", sorted), 0) << Slurp(sorted + ".log");
  const std::string shuffled = *dir_ + "/shuffled_export";
  fs::remove_all(shuffled);
  fs::copy(*dir_ + "/export", shuffled);
  {
    // The last hour's rows first, then the rest: each day's own rows keep
    // their order.
    std::ifstream in(*dir_ + "/export/counts.csv");
    std::string header, line, early, late;
    std::getline(in, header);
    while (std::getline(in, line))
      (std::stod(line.substr(0, line.find(','))) >= 7200 ? late : early) +=
          line + "\n";
    std::ofstream(shuffled + "/counts.csv") << header << "\n" << late << early;
  }
  const std::string out = *dir_ + "/from_shuffled";
  ASSERT_EQ(Split(shuffled, out, "--max-open-files 3"), 0)
      << Slurp(out + ".log");
  for (const char* day : {"day_00000", "day_00001", "day_00002"})
    for (const char* f : {"counts.csv", "flows.csv", "timing.csv"}) {
      auto Body = [](const std::string& p) {
        std::string body;
        std::ifstream in(p);
        for (std::string l; std::getline(in, l);)
          if (l.empty() || l[0] != '#') body += l + "\n";
        return body;
      };
      const std::string a = Body(sorted + "/" + day + "/" + f);
      EXPECT_FALSE(a.empty());
      EXPECT_EQ(a, Body(out + "/" + day + "/" + f)) << day << "/" << f;
    }
}

TEST_F(SplitEndToEnd, ABadTimeNamesTheExportsLineAndLeavesNoDay) {
  const std::string bad = *dir_ + "/bad_export";
  fs::remove_all(bad);
  fs::copy(*dir_ + "/export", bad);
  std::string counts = Slurp(bad + "/counts.csv");
  const std::size_t line4 =
      counts.find('\n', counts.find('\n', counts.find('\n') + 1) + 1) + 1;
  counts.insert(line4, "soon,N_T1,3\n");
  std::ofstream(bad + "/counts.csv") << counts;
  const std::string out = *dir_ + "/bad_split";
  EXPECT_EQ(Split(bad, out), 65) << Slurp(out + ".log");
  EXPECT_NE(Slurp(out + ".log").find("counts.csv:4: column time_s"),
            std::string::npos)
      << Slurp(out + ".log");
  EXPECT_FALSE(fs::exists(out + "/manifest.csv"));
  EXPECT_FALSE(fs::exists(out + "/run.json"));
  // No day file, whole or partial: the marker of a split in progress alone.
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_TRUE(e.is_directory() || e.path().filename() == "split.in_progress")
        << e.path();
}

// The day files' rows (not the provenance lines, which name the --out).
std::map<std::string, std::string> DayBodies(const std::string& split) {
  std::map<std::string, std::string> bodies;
  for (const auto& e : fs::recursive_directory_iterator(split)) {
    // Sidecars name the --out in their provenance.
    if (!e.is_regular_file() ||
        e.path().string().find("-metadata.json") != std::string::npos)
      continue;
    std::string body;
    std::ifstream in(e.path());
    for (std::string l; std::getline(in, l);)
      if (l.empty() || l[0] != '#') body += l + "\n";
    bodies[fs::relative(e.path(), split).string()] = body;
  }
  return bodies;
}

// A full disk (a file size limit) is exit 74 and leaves no day file and no
// manifest; a kill -9 at any moment, then a rerun into the same --out,
// gives the uninterrupted split.
TEST_F(SplitEndToEnd, AFailedOrKilledSplitLeavesNoResultAndARerunMends) {
  const std::string full = *dir_ + "/full";
  EXPECT_EQ(
      RunShell("trap '' XFSZ; ulimit -f 64; " + std::string(D2TSC_BINARY) +
                   " split " + InferInputs(*dir_ + "/export") +
                   " --day-s 3600 --out " + full,
               full + ".log"),
      74)
      << Slurp(full + ".log");
  EXPECT_NE(Slurp(full + ".log").find("write failed"), std::string::npos)
      << Slurp(full + ".log");
  EXPECT_FALSE(fs::exists(full + "/manifest.csv"));
  EXPECT_FALSE(fs::exists(full + "/run.json"));
  for (const auto& e : fs::recursive_directory_iterator(full))
    EXPECT_TRUE(e.is_directory() || e.path().filename() == "split.in_progress")
        << e.path();

  const std::string reference = *dir_ + "/uninterrupted";
  ASSERT_EQ(Split(*dir_ + "/export", reference), 0);
  const std::string out = *dir_ + "/killed";
  std::mt19937 rng(13);
  // A split of this export takes about 1.2 s, start-up included.
  std::uniform_int_distribution<int> delay_us(20000, 1100000);
  for (int kill_number = 0; kill_number < 6; ++kill_number) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string cmd = "exec " + std::string(D2TSC_BINARY) + " split " +
                              InferInputs(*dir_ + "/export") +
                              " --day-s 3600 --out " + out +
                              " > /dev/null 2>&1";
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    // Killed or finished: a manifest only beside a complete run.json.
    if (fs::exists(out + "/manifest.csv")) {
      EXPECT_TRUE(fs::exists(out + "/run.json"));
    }
  }
  ASSERT_EQ(Split(*dir_ + "/export", out), 0) << Slurp(out + ".log");
  std::map<std::string, std::string> want = DayBodies(reference),
                                     got = DayBodies(out);
  want.erase("run.json");
  got.erase("run.json");
  EXPECT_EQ(got, want);
}

}  // namespace
// The day files and the manifest read with pandas' defaults.
TEST_F(SplitEndToEnd, EveryCsvOutputReadsWithPandasDefaults) {
  const std::string out = *dir_ + "/pandas";
  ASSERT_EQ(Split(*dir_ + "/export", out), 0) << Slurp(out + ".log");
  bool ok = false;
  const std::string report = testing::PandasReadsEveryCsv(
      {*dir_ + "/export", out, out + "/day_00001"}, *dir_, &ok);
  EXPECT_TRUE(ok) << report;
}

}  // namespace d2tsc
