// End-to-end: the batch labeller (issue 16). A manifest of model-generated
// intersection-days is labelled as `d2tsc infer` would label each; a rerun
// skips finished shards and redoes changed ones; a bad shard fails alone; a
// kill -9 at a random moment and a rerun give the uninterrupted run's files;
// two MPI ranks and two threads give the one-process files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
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
using testing::RunD2tsc;
using testing::Slurp;

const char* const kResults[] = {"lane_cycles.csv", "rewards.csv",
                                "performance.csv", "gp_kernels.csv",
                                "rejects.csv"};

// run.json without what differs between two runs of the same work: when,
// and (`any_threads`) the thread count it records.
std::string RunJsonWithoutTimes(const std::string& path, bool any_threads) {
  nlohmann::json j = nlohmann::json::parse(Slurp(path));
  j.erase("started");
  j.erase("finished");
  j.erase("seconds");
  if (any_threads) {
    nlohmann::json options = nlohmann::json::array();
    for (const auto& o : j["options"])
      if (o.get<std::string>().rfind("--threads ", 0) != 0)
        options.push_back(o);
    j["options"] = options;
  }
  return j.dump();
}

class LabelEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(fs::temp_directory_path() /
                           ("d2tsc_label_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    // Shards of different sizes: the largest is handed out first.
    const std::vector<std::pair<int, double>> days = {
        {1, 0.5}, {2, 1.0}, {3, 0.5}, {4, 0.75}};
    std::ofstream m(*dir_ + "/manifest.csv");
    m << "intersection,counts,flows,timing,out\n";
    for (const auto& [seed, hours] : days) {
      const std::string day = "day" + std::to_string(seed);
      ASSERT_EQ(RunD2tsc("synth --out " + *dir_ + "/" + day + " --hours " +
                             std::to_string(hours) + " --seed " +
                             std::to_string(seed),
                         *dir_ + "/synth.log"),
                0)
          << Slurp(*dir_ + "/synth.log");
      // Relative to the manifest's directory.
      m << day << "/intersection.json," << day << "/counts.csv," << day
        << "/flows.csv," << day << "/timing.csv,out/" << day << "\n";
    }
    m.close();
    // The uninterrupted one-process run every other run must reproduce.
    const auto start = std::chrono::steady_clock::now();
    ASSERT_EQ(Label("--threads 1", *dir_ + "/reference.log"), 0)
        << Slurp(*dir_ + "/reference.log");
    reference_seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    fs::copy(*dir_ + "/out", *dir_ + "/reference", fs::copy_options::recursive);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static int Label(const std::string& options, const std::string& log) {
    return RunD2tsc("label --manifest " + *dir_ + "/manifest.csv " + options,
                    log);
  }
  static std::vector<std::string> Days() {
    return {"day1", "day2", "day3", "day4"};
  }
  // Every shard's files are the reference run's, byte for byte (run.json
  // but for its times, and its --threads when `any_threads`).
  static void ExpectReferenceOutputs(const std::string& what,
                                     bool any_threads = false) {
    for (const std::string& day : Days()) {
      const std::string out = *dir_ + "/out/" + day;
      const std::string ref = *dir_ + "/reference/" + day;
      for (const char* f : kResults)
        EXPECT_EQ(Slurp(out + "/" + f), Slurp(ref + "/" + f))
            << what << ": " << day << "/" << f;
      ASSERT_TRUE(fs::exists(out + "/run.json")) << what << ": " << day;
      EXPECT_EQ(RunJsonWithoutTimes(out + "/run.json", any_threads),
                RunJsonWithoutTimes(ref + "/run.json", any_threads))
          << what << ": " << day;
    }
  }
  static std::string* dir_;
  static double reference_seconds_;  // the uninterrupted run's wall time
};
std::string* LabelEndToEnd::dir_ = nullptr;
double LabelEndToEnd::reference_seconds_ = 0.0;

TEST_F(LabelEndToEnd, EachShardIsWhatInferWrites) {
  const std::string out = *dir_ + "/infer_day2";
  ASSERT_EQ(RunD2tsc("infer " + InferInputs(*dir_ + "/day2") +
                         " --threads 1 --out " + out,
                     *dir_ + "/infer.log"),
            0)
      << Slurp(*dir_ + "/infer.log");
  // The provenance lines name the --out; the rest is the same.
  auto Body = [](const std::string& path) {
    std::ifstream in(path);
    std::string body;
    for (std::string line; std::getline(in, line);)
      if (line.empty() || line[0] != '#') body += line + "\n";
    return body;
  };
  for (const char* f : kResults) {
    const std::string body = Body(out + "/" + f);
    EXPECT_FALSE(body.empty()) << f;
    EXPECT_EQ(Body(*dir_ + "/reference/day2/" + f), body) << f;
  }
  const std::string log = Slurp(*dir_ + "/reference.log");
  EXPECT_NE(log.find("shards 4 = done 4 + skipped 0 + failed 0"),
            std::string::npos)
      << log;
}

TEST_F(LabelEndToEnd, ARerunSkipsFinishedShardsAndRedoesChangedOnes) {
  fs::remove_all(*dir_ + "/out");
  fs::copy(*dir_ + "/reference", *dir_ + "/out", fs::copy_options::recursive);
  const std::string log = *dir_ + "/rerun.log";
  ASSERT_EQ(Label("--threads 1", log), 0) << Slurp(log);
  EXPECT_NE(Slurp(log).find("done 0 + skipped 4 + failed 0"), std::string::npos)
      << Slurp(log);
  ExpectReferenceOutputs("skipped");

  // A damaged output and a changed option are redone, not trusted.
  std::ofstream(*dir_ + "/out/day3/rewards.csv", std::ios::app) << "1,2\n";
  ASSERT_EQ(Label("--threads 1", log), 0) << Slurp(log);
  EXPECT_NE(Slurp(log).find("done 1 + skipped 3"), std::string::npos)
      << Slurp(log);
  EXPECT_NE(Slurp(log).find("redone: output"), std::string::npos) << Slurp(log);
  ExpectReferenceOutputs("damaged output redone");
  ASSERT_EQ(
      Label("--threads 1 --seed 2 --summary " + *dir_ + "/seed2.csv", log), 0)
      << Slurp(log);
  EXPECT_NE(Slurp(log).find("done 4 + skipped 0"), std::string::npos)
      << Slurp(log);
  EXPECT_NE(Slurp(*dir_ + "/out/day1/lane_cycles.csv"),
            Slurp(*dir_ + "/reference/day1/lane_cycles.csv"));
  for (const auto& row : Records(*dir_ + "/seed2.csv"))
    EXPECT_NE(row.at("message").find("options differ"), std::string::npos);
}

TEST_F(LabelEndToEnd, AKillAtARandomMomentThenARerunGivesTheSameFiles) {
  std::mt19937 rng(16);
  // Each kill comes 2-28% of the uninterrupted run's time after its start:
  // a run killed goes on from the shards finished before, so three kills
  // leave work for the rerun however fast the batch is. (Fixed delays of
  // 50-1 500 ms had been chosen for a 6 s batch; once it took 2 s, the
  // kills could miss it.)
  std::uniform_real_distribution<double> share(0.02, 0.28);
  fs::remove_all(*dir_ + "/out");
  for (int kill_number = 0; kill_number < 3; ++kill_number) {
    const int delay =
        static_cast<int>(1000.0 * share(rng) * reference_seconds_);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string cmd = "exec " + std::string(D2TSC_BINARY) +
                              " label --manifest " + *dir_ +
                              "/manifest.csv --threads 1 > /dev/null 2>&1";
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
  }
  const std::string log = *dir_ + "/after_kill.log";
  ASSERT_EQ(Label("--threads 1", log), 0) << Slurp(log);
  EXPECT_EQ(Slurp(log).find("done 0 +"), std::string::npos)
      << "the kills left nothing to redo: " << Slurp(log);
  ExpectReferenceOutputs("killed and rerun");
}

TEST_F(LabelEndToEnd, TwoMpiRanksAndTwoThreadsGiveTheOneProcessFiles) {
  fs::remove_all(*dir_ + "/out");
  const std::string log = *dir_ + "/threads.log";
  ASSERT_EQ(Label("--threads 2", log), 0) << Slurp(log);
  ExpectReferenceOutputs("--threads 2", true);

  fs::remove_all(*dir_ + "/out");
  // As root (CI's container) Open MPI needs leave to run; 2 ranks may
  // exceed the slots a small machine advertises; an empty rsh agent keeps
  // the launch on this machine without ssh, which a container may lack.
  const std::string mpirun =
      std::string("OMPI_MCA_plm_rsh_agent= mpirun --oversubscribe ") +
      (::geteuid() == 0 ? "--allow-run-as-root " : "") + "-n 2 ";
  const std::string mpi_log = *dir_ + "/mpi.log";
  const int status = std::system((mpirun + D2TSC_BINARY +
                                  " label --mpi on --threads 1 --manifest " +
                                  *dir_ + "/manifest.csv --summary " + *dir_ +
                                  "/mpi_summary.csv > " + mpi_log + " 2>&1")
                                     .c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << Slurp(mpi_log);
  EXPECT_NE(Slurp(mpi_log).find("on 2 processes"), std::string::npos)
      << Slurp(mpi_log);
  ExpectReferenceOutputs("mpirun -n 2", true);
  // Both ranks labelled shards.
  std::set<std::string> ranks;
  for (const auto& row : Records(*dir_ + "/mpi_summary.csv"))
    ranks.insert(row.at("rank"));
  EXPECT_EQ(ranks, (std::set<std::string>{"0", "1"}));
}

TEST_F(LabelEndToEnd, ABadShardFailsAloneAndIsInTheSummary) {
  const std::string bad = *dir_ + "/bad";
  fs::remove_all(bad);
  fs::copy(*dir_ + "/day1", bad);
  {
    std::string counts = Slurp(bad + "/counts.csv");
    const std::size_t line3 = counts.find('\n', counts.find('\n') + 1) + 1;
    counts.insert(line3, "12x,N_T1,3\n");
    std::ofstream(bad + "/counts.csv") << counts;
  }
  const std::string manifest = *dir_ + "/with_bad.csv";
  std::ofstream(manifest) << "out,intersection,counts,flows,timing\n"
                          << "out_bad/bad,bad/intersection.json,bad/counts.csv,"
                             "bad/flows.csv,bad/timing.csv\n"
                          << "out_bad/day3,day3/intersection.json,"
                             "day3/counts.csv,day3/flows.csv,day3/timing.csv\n";
  const std::string log = *dir_ + "/bad.log";
  EXPECT_EQ(RunD2tsc("label --threads 1 --manifest " + manifest +
                         " --summary " + *dir_ + "/bad_summary.csv",
                     log),
            1)
      << Slurp(log);
  EXPECT_NE(Slurp(log).find("done 1 + skipped 0 + failed 1"), std::string::npos)
      << Slurp(log);
  EXPECT_TRUE(fs::exists(*dir_ + "/out_bad/day3/run.json"));
  EXPECT_FALSE(fs::exists(*dir_ + "/out_bad/bad/run.json"));
  const auto rows = Records(*dir_ + "/bad_summary.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("status"), "failed");
  EXPECT_EQ(rows[0].at("exit_code"), "65");
  EXPECT_NE(rows[0].at("message").find("counts.csv:3: column time_s"),
            std::string::npos)
      << rows[0].at("message");
  EXPECT_EQ(rows[1].at("status"), "done");
  EXPECT_EQ(std::stol(rows[1].at("rows_read")),
            std::stol(rows[1].at("rows_kept")) +
                std::stol(rows[1].at("rows_rejected")));
}

TEST_F(LabelEndToEnd, AManifestMistakeNamesItsLineAndColumn) {
  const std::string manifest = *dir_ + "/duplicate.csv";
  std::ofstream(manifest)
      << "intersection,counts,flows,timing,out\n"
      << "day1/intersection.json,day1/counts.csv,day1/flows.csv,"
         "day1/timing.csv,out_dup\n"
      << "day3/intersection.json,day3/counts.csv,day3/flows.csv,"
         "day3/timing.csv,./out_dup\n"
      << "day3/intersection.json,,day3/flows.csv,day3/timing.csv,o\n";
  const std::string log = *dir_ + "/duplicate.log";
  EXPECT_EQ(RunD2tsc("label --manifest " + manifest, log), 65) << Slurp(log);
  EXPECT_NE(Slurp(log).find("duplicate.csv:3: column out"), std::string::npos)
      << Slurp(log);
  std::ofstream(manifest) << "intersection,counts,flows,timing,out\n"
                          << "day3/intersection.json,,day3/flows.csv,"
                             "day3/timing.csv,o\n";
  EXPECT_EQ(RunD2tsc("label --manifest " + manifest, log), 65) << Slurp(log);
  EXPECT_NE(Slurp(log).find("duplicate.csv:2: column counts"),
            std::string::npos)
      << Slurp(log);
  std::ofstream(manifest) << "intersection,counts,flows,timing\n";
  EXPECT_EQ(RunD2tsc("label --manifest " + manifest, log), 65) << Slurp(log);
  EXPECT_NE(Slurp(log).find("out"), std::string::npos) << Slurp(log);
}

}  // namespace
// The shards' files and the summary read with pandas' defaults.
TEST_F(LabelEndToEnd, EveryCsvOutputReadsWithPandasDefaults) {
  ASSERT_EQ(Label("--threads 1 --summary " + *dir_ + "/summary/label.csv",
                  *dir_ + "/pandas.log"),
            0);
  bool ok = false;
  const std::string report = testing::PandasReadsEveryCsv(
      {*dir_ + "/out/day1", *dir_ + "/summary"}, *dir_, &ok);
  EXPECT_TRUE(ok) << report;
}

}  // namespace d2tsc
