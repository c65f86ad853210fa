// End-to-end: nothing lost, nothing silent (issue 13). Failed writes, an
// unusable --out, a kill at any moment, a failed rerun into a used --out,
// and the common mistakes of a field export each end in a clear error and
// an exit code, never in exit 0 over a missing, truncated or stale result.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>

#include "estimation/io/run_record.h"
#include "tests/d2tsc_runner.h"
#include "tests/svg_legend_check.h"

namespace d2tsc {
namespace {

namespace fs = std::filesystem;
using testing::InferInputs;
using testing::RunD2tsc;
using testing::RunShell;
using testing::Slurp;

class IoEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(fs::temp_directory_path() /
                           ("d2tsc_io_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    ASSERT_EQ(RunD2tsc("synth --out " + *dir_ +
                           "/day --hours 0.75 --start "
                           "28800 --seed 3",
                       *dir_ + "/synth.log"),
              0)
        << Slurp(*dir_ + "/synth.log");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  // A copy of the day to break.
  std::string Copy(const std::string& name) {
    const std::string d = *dir_ + "/" + name;
    fs::remove_all(d);
    fs::copy(*dir_ + "/day", d);
    return d;
  }
  static std::string Infer(const std::string& in, const std::string& out) {
    return std::string(D2TSC_BINARY) + " infer " + InferInputs(in) +
           " --iterations 200 --threads 1 --out " + out;
  }
  static std::string* dir_;
};
std::string* IoEndToEnd::dir_ = nullptr;

// Every output named in run.json has the bytes and CRC it records.
void ExpectRunRecordMatches(const std::string& out) {
  const nlohmann::json j = nlohmann::json::parse(Slurp(out + "/run.json"));
  EXPECT_EQ(j["command"], "infer");
  int written = 0;
  for (const auto& o : j["outputs"]) {
    if (!o["written"].get<bool>()) continue;
    ++written;
    const FileDigest d = DigestFile(out + "/" + o["file"].get<std::string>());
    EXPECT_EQ(d.bytes, o["bytes"].get<std::uintmax_t>()) << o["file"];
    char crc[16];
    std::snprintf(crc, sizeof crc, "%08x", d.crc32);
    EXPECT_EQ(crc, o["crc32"].get<std::string>()) << o["file"];
  }
  EXPECT_GE(written, 3);
}

TEST_F(IoEndToEnd, ACompleteRunEndsWithItsRecord) {
  const std::string out = *dir_ + "/ok";
  ASSERT_EQ(RunShell(Infer(*dir_ + "/day", out), out + ".log"), 0)
      << Slurp(out + ".log");
  ExpectRunRecordMatches(out);
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos)
        << e.path();
}

TEST_F(IoEndToEnd, PredictiveQuantilesAreWrittenBesideThePosterior) {
  const std::string out = *dir_ + "/ok_pred";
  ASSERT_EQ(RunShell(Infer(*dir_ + "/day", out), out + ".log"), 0);
  int ok = 0, wider = 0;
  for (const auto& r : testing::Records(out + "/lane_cycles.csv")) {
    if (r.at("status") != "ok") continue;
    ++ok;
    const double p05 = std::stod(r.at("max_queue_m_p05")),
                 p50 = std::stod(r.at("max_queue_m_p50")),
                 p95 = std::stod(r.at("max_queue_m_p95"));
    EXPECT_LE(p05, p50);
    EXPECT_LE(p50, p95);
    wider += p95 - p05 > std::stod(r.at("max_queue_m_q95")) -
                             std::stod(r.at("max_queue_m_q05"));
  }
  ASSERT_GT(ok, 100);
  EXPECT_GT(wider, ok / 2);  // the model's error widens most of them
  const auto rewards = testing::Records(out + "/rewards.csv");
  ASSERT_FALSE(rewards.empty());
  EXPECT_NE(rewards[0].at("total_delay_veh_s_p95"), "nan");
  const std::string none = *dir_ + "/no_pred";
  ASSERT_EQ(
      RunShell(Infer(*dir_ + "/day", none) + " --interval-calibration none",
               none + ".log"),
      0);
  for (const auto& r : testing::Records(none + "/lane_cycles.csv"))
    EXPECT_EQ(r.at("max_queue_m_p95"), "nan");
}

TEST_F(IoEndToEnd, ReportAuditsFieldDataWithoutTruth) {
  const std::string est = *dir_ + "/field_est";
  ASSERT_EQ(RunShell(Infer(*dir_ + "/day", est), est + ".log"), 0);
  // Field data: the infer inputs only, no truth files.
  const std::string field = *dir_ + "/field";
  fs::create_directories(field);
  for (const char* f : {"intersection.json", "counts.csv"})
    fs::copy_file(*dir_ + "/day/" + f, field + "/" + f,
                  fs::copy_options::overwrite_existing);
  const std::string report = std::string(D2TSC_BINARY) +
                             " report --estimates " + est + " --out " + field +
                             "/report.html";
  ASSERT_EQ(RunShell(report + " --data " + field, field + ".log"), 0)
      << Slurp(field + ".log");
  const std::string html = Slurp(field + "/report.html");
  EXPECT_NE(html.find("No truth given"), std::string::npos);
  EXPECT_NE(html.find("Can I use each lane?"), std::string::npos);
  for (const char* lane : {"N_L", "E_T1", "W_TR"})
    EXPECT_NE(html.find(std::string("<td class=l>") + lane +
                        "</td><td class=l "
                        "style"),
              std::string::npos)
        << lane << " has no verdict row";
  EXPECT_EQ(html.find("id=\"metrics\""), std::string::npos);
  // Its navigation links only sections it has, and its legends are off the
  // data.
  for (size_t p = html.find("href=\"#"); p != std::string::npos;
       p = html.find("href=\"#", p + 1)) {
    const std::string id = html.substr(p + 7, html.find('"', p + 7) - p - 7);
    EXPECT_NE(html.find("id=\"" + id + "\""), std::string::npos)
        << "link to nothing: #" << id;
  }
  int plots = 0, legends = 0;
  EXPECT_EQ(testing::LegendOffTheData(html, &plots, &legends), "");
  EXPECT_GE(plots, 16 * 2);
  // The report reads the run's options from its run.json (the FD it
  // fitted with): estimates without one are refused, naming the file.
  const std::string bare = *dir_ + "/bare_est";
  fs::create_directories(bare);
  fs::copy_file(est + "/lane_cycles.csv", bare + "/lane_cycles.csv",
                fs::copy_options::overwrite_existing);
  fs::copy_file(est + "/rewards.csv", bare + "/rewards.csv",
                fs::copy_options::overwrite_existing);
  EXPECT_EQ(RunShell(std::string(D2TSC_BINARY) + " report --estimates " + bare +
                         " --data " + field + " --out " + field + "/bare.html",
                     field + "4.log"),
            65);
  EXPECT_NE(Slurp(field + "4.log").find("bare_est/run.json"), std::string::npos)
      << Slurp(field + "4.log");
  // Sampler options belong to infer: the report has none to disagree with.
  EXPECT_EQ(RunShell(report + " --data " + field + " --iterations 4000",
                     field + "5.log"),
            64);
  // Both or neither of --truth and --data is a usage error.
  EXPECT_EQ(RunShell(report, field + "2.log"), 64);
  EXPECT_EQ(RunShell(report + " --data " + field + " --truth " + *dir_ + "/day",
                     field + "3.log"),
            64);
}

TEST_F(IoEndToEnd, AFailedWriteIsAnIoErrorAndLeavesNoResult) {
  // A 64 KiB file size limit, with SIGXFSZ ignored so the write fails with
  // EFBIG as on a full disk.
  const std::string out = *dir_ + "/full";
  EXPECT_EQ(
      RunShell("trap '' XFSZ; ulimit -f 64; " + Infer(*dir_ + "/day", out),
               out + ".log"),
      74)
      << Slurp(out + ".log");
  EXPECT_NE(Slurp(out + ".log").find("write failed"), std::string::npos)
      << Slurp(out + ".log");
  EXPECT_FALSE(fs::exists(out + "/lane_cycles.csv"));
  EXPECT_FALSE(fs::exists(out + "/run.json"));
  EXPECT_FALSE(fs::exists(out + "/lane_cycles.csv.partial"));
}

// The same for synth, whose files (a day's counts run to megabytes) are
// written whole or not at all too.
TEST_F(IoEndToEnd, AFailedSynthWriteLeavesNoDay) {
  const std::string out = *dir_ + "/full_synth";
  EXPECT_EQ(
      RunShell("trap '' XFSZ; ulimit -f 64; " + std::string(D2TSC_BINARY) +
                   " synth --out " + out + " --seed 4",
               out + ".log"),
      74)
      << Slurp(out + ".log");
  EXPECT_NE(Slurp(out + ".log").find("write failed"), std::string::npos)
      << Slurp(out + ".log");
  for (const char* f : {"counts.csv", "flows.csv", "timing.csv",
                        "truth_lane_cycles.csv", "intersection.json"}) {
    EXPECT_FALSE(fs::exists(out + "/" + f)) << f;
    EXPECT_FALSE(fs::exists(out + "/" + f + ".partial")) << f;
  }
}

TEST_F(IoEndToEnd, AnUnusableOutStopsBeforeTheFit) {
  std::ofstream(*dir_ + "/a_file") << "x\n";
  const std::string log = *dir_ + "/unusable.log";
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(RunShell(Infer(*dir_ + "/day", *dir_ + "/a_file/out"), log), 73);
  const double s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  const std::string err = Slurp(log);
  EXPECT_NE(err.find("a_file/out"), std::string::npos) << err;
  EXPECT_EQ(err.find("terminate called"), std::string::npos) << err;
  EXPECT_EQ(err.find("lane-cycles"), std::string::npos) << "fit ran: " << err;
  EXPECT_LT(s, 30.0);
}

TEST_F(IoEndToEnd, AFailedRerunLeavesNoStaleResult) {
  const std::string in = Copy("rerun"), out = *dir_ + "/rerun_out";
  ASSERT_EQ(RunShell(Infer(in, out), out + ".log"), 0) << Slurp(out + ".log");
  ASSERT_TRUE(fs::exists(out + "/run.json"));
  std::ofstream(in + "/counts.csv", std::ios::app) << "oops,N_L,1\n";
  EXPECT_EQ(RunShell(Infer(in, out), out + "2.log"), 65);
  EXPECT_FALSE(fs::exists(out + "/run.json"));
  EXPECT_FALSE(fs::exists(out + "/lane_cycles.csv"));
  EXPECT_FALSE(fs::exists(out + "/rewards.csv"));
}

TEST_F(IoEndToEnd, AKillAtAnyMomentLeavesACompleteResultOrNone) {
  for (int delay_ms : {100, 400, 800, 1200, 1600, 2000, 2600, 3200}) {
    const std::string out = *dir_ + "/kill" + std::to_string(delay_ms);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string cmd =
          "exec " + Infer(*dir_ + "/day", out) + " > /dev/null 2>&1";
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    if (fs::exists(out + "/run.json")) {
      ExpectRunRecordMatches(out);
      continue;
    }
    // No record: whatever carries a result's name is whole (it ends its
    // last row), and nothing claims completeness.
    for (const char* name : {"lane_cycles.csv", "rewards.csv", "rejects.csv"}) {
      const std::string p = out + "/" + name;
      if (!fs::exists(p)) continue;
      const std::string text = Slurp(p);
      ASSERT_FALSE(text.empty()) << p;
      EXPECT_EQ(text.back(), '\n') << p << " cut mid-row";
    }
  }
}

TEST_F(IoEndToEnd, ExportMistakesAreClearErrors) {
  struct Case {
    std::string name;
    std::function<void(const std::string&)> breakit;
    std::string expect;
  };
  auto rewrite = [](const std::string& path,
                    const std::function<std::string(std::string)>& edit) {
    const std::string text = Slurp(path);
    std::ofstream(path) << edit(text);
  };
  const std::vector<Case> cases = {
      {"header_only",
       [&](const std::string& d) {
         rewrite(d + "/counts.csv", [](std::string) {
           return std::string("time_s,lane,count_veh\n");
         });
       },
       "no data rows"},
      {"milliseconds",
       [&](const std::string& d) {
         rewrite(d + "/counts.csv", [](std::string t) {
           return std::regex_replace(t, std::regex("\n([0-9]+),"), "\n$01000,");
         });
       },
       "milliseconds"},
      {"flows_900s",
       [&](const std::string& d) {
         rewrite(d + "/flows.csv", [](std::string t) {
           // Keep one interval in three, as a 900-s export would have.
           std::string out;
           std::istringstream in(t);
           for (std::string line; std::getline(in, line);) {
             const auto comma = line.find(',');
             bool keep = true;
             if (!line.empty() && std::isdigit(line[0]))
               keep = std::stol(line.substr(0, comma)) % 900 == 0;
             if (keep) out += line + "\n";
           }
           return out;
         });
       },
       "flow intervals are 900 s apart"},
      {"lane_without_flows",
       [&](const std::string& d) {
         rewrite(d + "/flows.csv", [](std::string t) {
           return std::regex_replace(t, std::regex("[0-9.]+,N_L,[0-9]+\n"), "");
         });
       },
       "lanes with counts but no flow rows"},
  };
  for (const Case& c : cases) {
    const std::string d = Copy(c.name);
    c.breakit(d);
    const std::string log = d + ".log";
    EXPECT_EQ(RunShell(Infer(d, d + "/out"), log), 65) << c.name << Slurp(log);
    EXPECT_NE(Slurp(log).find(c.expect), std::string::npos)
        << c.name << ": " << Slurp(log);
    EXPECT_FALSE(fs::exists(d + "/out/run.json")) << c.name;
  }
}

TEST_F(IoEndToEnd, QuotedFieldsBomAndCrlfReadAsThePlainFile) {
  const std::string d = Copy("quoted");
  {
    std::string t = Slurp(d + "/counts.csv");
    t = std::regex_replace(t, std::regex(",([A-Z]_[A-Z0-9]+),"), ",\"$1\",");
    t = std::regex_replace(t, std::regex("\n"), "\r\n");
    std::ofstream(d + "/counts.csv") << "\xEF\xBB\xBF" << t;
  }
  const std::string plain = *dir_ + "/plain_out", quoted = d + "/out";
  ASSERT_EQ(RunShell(Infer(*dir_ + "/day", plain), plain + ".log"), 0);
  ASSERT_EQ(RunShell(Infer(d, quoted), quoted + ".log"), 0)
      << Slurp(quoted + ".log");
  // Same rows read and kept, same estimates (the headers name the inputs,
  // so compare the data rows).
  auto data = [](const std::string& p) {
    std::string out;
    for (const auto& r : testing::Rows(p))
      for (const auto& f : r) out += f + ",";
    return out;
  };
  EXPECT_EQ(data(plain + "/lane_cycles.csv"),
            data(quoted + "/lane_cycles.csv"));
}

TEST_F(IoEndToEnd, ACycleBeyondTheTimingLimitsIsRejectedWithItsReason) {
  const std::string d = Copy("long_cycle");
  {
    std::ofstream(d + "/timing.csv", std::ios::app)
        << "1000000,1200,lag,300,300,300,280,3,2\n";
  }
  const std::string out = d + "/out";
  const int code = RunShell(Infer(d, out), out + ".log");
  const std::string rejects = Slurp(out + "/rejects.csv");
  EXPECT_NE(rejects.find("outside_timing_limits"), std::string::npos)
      << code << Slurp(out + ".log") << rejects;
}

TEST_F(IoEndToEnd, ValidateRefusesDuplicateAndNegativeTruths) {
  const std::string est = *dir_ + "/val_est";
  ASSERT_EQ(RunShell(Infer(*dir_ + "/day", est), est + ".log"), 0);
  const std::string validate =
      std::string(D2TSC_BINARY) + " validate --estimates " + est + " --truth ";
  {
    const std::string d = Copy("dup_truth");
    const std::string t = Slurp(d + "/truth_lane_cycles.csv");
    const auto last = t.rfind('\n', t.size() - 2);
    std::ofstream(d + "/truth_lane_cycles.csv", std::ios::app)
        << t.substr(last + 1);
    EXPECT_EQ(RunShell(validate + d + " --out " + d + "/v", d + ".log"), 65);
    EXPECT_NE(Slurp(d + ".log").find("a second truth row"), std::string::npos)
        << Slurp(d + ".log");
  }
  {
    const std::string d = Copy("neg_truth");
    std::string t = Slurp(d + "/truth_lane_cycles.csv");
    // The first data row's max queue made negative.
    const size_t header = t.find("lane,cycle_start_s");
    const std::string names = t.substr(header, t.find('\n', header) - header);
    int column = 0;
    for (size_t i = 0; i < names.find("max_queue_m"); ++i)
      column += names[i] == ',';
    size_t field = t.find('\n', header) + 1;
    for (int i = 0; i < column; ++i) field = t.find(',', field) + 1;
    t.insert(field, "-");
    std::ofstream(d + "/truth_lane_cycles.csv") << t;
    EXPECT_EQ(RunShell(validate + d + " --out " + d + "/v", d + ".log"), 65);
    EXPECT_NE(Slurp(d + ".log").find("cannot be negative"), std::string::npos)
        << Slurp(d + ".log");
  }
}

}  // namespace
// synth's, infer's and validate's CSVs read with pandas' defaults: no '#'
// line in them, the provenance and column meanings in the sidecars.
TEST_F(IoEndToEnd, EveryCsvOutputReadsWithPandasDefaults) {
  const std::string out = *dir_ + "/pandas";
  ASSERT_EQ(RunShell(Infer(*dir_ + "/day", out), out + ".log"), 0)
      << Slurp(out + ".log");
  ASSERT_EQ(RunD2tsc("validate --estimates " + out + " --truth " + *dir_ +
                         "/day --out " + out + "/val",
                     out + "/val.log"),
            0)
      << Slurp(out + "/val.log");
  bool ok = false;
  const std::string report = testing::PandasReadsEveryCsv(
      {*dir_ + "/day", out, out + "/val"}, *dir_, &ok);
  EXPECT_TRUE(ok) << report;
  // The sidecar says what each column means.
  const nlohmann::json meta =
      nlohmann::json::parse(Slurp(out + "/lane_cycles.csv-metadata.json"));
  EXPECT_EQ(meta["url"], "lane_cycles.csv");
  int described = 0, columns = 0;
  for (const auto& c : meta["tableSchema"]["columns"]) {
    ++columns;
    described += c.contains("dc:description");
  }
  EXPECT_GT(columns, 20);
  EXPECT_GT(described, columns / 2);
  ExpectRunRecordMatches(out);
}

}  // namespace d2tsc
