// End-to-end runs of the d2tsc binary on a model-generated day.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/d2tsc_runner.h"

namespace {

using d2tsc::testing::InferInputs;
using d2tsc::testing::Rows;
using d2tsc::testing::RunD2tsc;
using d2tsc::testing::RunShell;
using d2tsc::testing::Slurp;

class InferEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = (std::filesystem::temp_directory_path() / "d2tsc_e2e").string();
    std::filesystem::remove_all(dir_);
    ASSERT_EQ(RunD2tsc("synth --model paper --out " + dir_ +
                           "/day --hours 1.5 --start 25200 --seed 3",
                       dir_ + ".synth.log"),
              0);
  }
  static std::string dir_;
};
std::string InferEndToEnd::dir_;

TEST_F(InferEndToEnd, OutputIsByteIdenticalWithOneAndTwoThreads) {
  const std::string day = dir_ + "/day";
  ASSERT_EQ(RunD2tsc("infer " + InferInputs(day) + " --out " + dir_ +
                         "/t1 --threads 1 --seed 9",
                     dir_ + "/t1.log"),
            0)
      << Slurp(dir_ + "/t1.log");
  ASSERT_EQ(RunD2tsc("infer " + InferInputs(day) + " --out " + dir_ +
                         "/t2 --threads 2 --seed 9",
                     dir_ + "/t2.log"),
            0);
  for (const char* f : {"lane_cycles.csv", "rewards.csv", "rejects.csv"}) {
    const std::string a = Slurp(dir_ + "/t1/" + f),
                      b = Slurp(dir_ + "/t2/" + f);
    ASSERT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, b) << f;
  }
  // The provenance is in the sidecar, and the CSV is plain.
  const std::string lc = Slurp(dir_ + "/t1/lane_cycles.csv");
  const std::string meta = Slurp(dir_ + "/t1/lane_cycles.csv-metadata.json");
  EXPECT_NE(meta.find("d2tsc "), std::string::npos);
  EXPECT_NE(meta.find("--seed 9"), std::string::npos);
  EXPECT_EQ(lc.find('#'), std::string::npos);
  EXPECT_NE(lc.find("\nN_T1,"), std::string::npos);
  // A model-generated day has nothing to reject.
  const std::string log = Slurp(dir_ + "/t1.log");
  EXPECT_NE(log.find("+ rejected 0 "), std::string::npos) << log;
}

// One binary on an AVX2 node and on an AVX-512 one: the sampler's kernels
// dispatch to either with the same bits, so the estimates are the same.
TEST_F(InferEndToEnd, OutputIsByteIdenticalOnTheAvx2Path) {
  const std::string day = dir_ + "/day";
  const std::string infer = std::string(D2TSC_BINARY) + " infer " +
                            InferInputs(day) + " --threads 2 --seed 9 --out ";
  ASSERT_EQ(RunShell(infer + dir_ + "/best", dir_ + "/best.log"), 0)
      << Slurp(dir_ + "/best.log");
  ASSERT_EQ(RunShell("D2TSC_SIMD_TARGET=AVX2 " + infer + dir_ + "/avx2",
                     dir_ + "/avx2.log"),
            0)
      << Slurp(dir_ + "/avx2.log");
  for (const char* f : {"lane_cycles.csv", "rewards.csv"}) {
    const std::string a = Slurp(dir_ + "/best/" + f),
                      b = Slurp(dir_ + "/avx2/" + f);
    ASSERT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, b) << f;
  }
  // A target the binary cannot run here is refused, naming the value.
  EXPECT_EQ(RunShell("D2TSC_SIMD_TARGET=NEON " + infer + dir_ + "/neon",
                     dir_ + "/neon.log"),
            64);
  EXPECT_NE(Slurp(dir_ + "/neon.log").find("D2TSC_SIMD_TARGET=NEON"),
            std::string::npos)
      << Slurp(dir_ + "/neon.log");
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/neon"));
}

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

TEST_F(InferEndToEnd, DelaysFollowTheModelTruth) {
  // On data generated from the paper's model, its own fit's lane-cycle
  // delays and interval totals must track the generating truth. (In spillback
  // the arrival rate is weakly identified and the posterior mean overstates
  // delay; the bounds here are on correlation and the median, which that does
  // not move.)
  const std::string day = dir_ + "/day";
  ASSERT_EQ(RunD2tsc("infer " + InferInputs(day) + " --model paper --out " +
                         dir_ + "/acc --seed 2",
                     dir_ + "/acc.log"),
            0);
  std::ifstream truth(day + "/truth_lane_cycles.csv"),
      est(dir_ + "/acc/lane_cycles.csv");
  std::string line;
  std::map<std::string, double> truth_delay;
  while (std::getline(truth, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("lane,", 0) == 0) continue;
    std::stringstream s(line);
    std::string f[11];
    for (auto& x : f) std::getline(s, x, ',');
    truth_delay[f[0] + "@" + f[1]] = std::stod(f[9]);
  }
  std::vector<double> e, t, ratio;
  std::map<std::string, std::pair<double, double>> by_interval;
  while (std::getline(est, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("lane,", 0) == 0) continue;
    std::stringstream s(line);
    std::vector<std::string> f;
    for (std::string x; std::getline(s, x, ',');) f.push_back(x);
    if (f[8] != "ok") continue;
    auto it = truth_delay.find(f[0] + "@" + f[1]);
    ASSERT_NE(it, truth_delay.end()) << line;
    e.push_back(std::stod(f[37]));  // delay_veh_s_mean
    t.push_back(it->second);
    if (it->second > 50) ratio.push_back(e.back() / t.back());
    by_interval[f[5]].first += e.back();
    by_interval[f[5]].second += t.back();
  }
  ASSERT_GT(e.size(), 400u);
  EXPECT_GT(Correlation(e, t), 0.9);
  std::sort(ratio.begin(), ratio.end());
  EXPECT_NEAR(ratio[ratio.size() / 2], 1.0, 0.1);
  std::vector<double> ie, it;
  for (const auto& [k, v] : by_interval)
    ie.push_back(v.first), it.push_back(v.second);
  EXPECT_GT(Correlation(ie, it), 0.95);
}

// A model-generated day in temp/name/day, fitted into name/est and
// validated into name/val; returns the directory.
std::string SynthInferValidate(const std::string& name,
                               const std::string& synth_args,
                               const std::string& infer_args) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / name).string();
  std::filesystem::remove_all(dir);
  EXPECT_EQ(
      RunD2tsc("synth --out " + dir + "/day " + synth_args, dir + ".synth.log"),
      0);
  EXPECT_EQ(RunD2tsc("infer " + InferInputs(dir + "/day") + " --out " + dir +
                         "/est " + infer_args,
                     dir + ".infer.log"),
            0)
      << Slurp(dir + ".infer.log");
  EXPECT_EQ(RunD2tsc("validate --estimates " + dir + "/est --truth " + dir +
                         "/day --out " + dir + "/val",
                     dir + ".val.log"),
            0)
      << Slurp(dir + ".val.log");
  return dir;
}

// A morning drawn from the Newell model itself (known theta, carried
// residual queues): the default fit recovers its queues and delays where
// the counts see them, and its 90% intervals cover most truths.
TEST(InferNewell, RecoversTheQueuesOfItsOwnModel) {
  const std::string dir = SynthInferValidate(
      "d2tsc_newell_e2e", "--hours 1.5 --start 25200 --seed 3", "--seed 2");
  ASSERT_FALSE(::testing::Test::HasFailure());
  EXPECT_NE(Slurp(dir + "/est/gp_kernels.csv").find("exp"), std::string::npos);
  // scope,group,quantity,estimator,n,mae,bias,r2,mape_n,mape,cover50,cover90
  int checked = 0;
  for (const auto& m : Rows(dir + "/val/metrics.csv")) {
    if (m[3] != "model") continue;
    if (m[0] == "regime" && m[1] == "undersaturated") {
      ++checked;
      if (m[2] == "max_queue_m") {
        EXPECT_LT(std::stod(m[9]), 0.1) << "MAPE";
      }
      if (m[2] == "delay_veh_s") {
        EXPECT_GT(std::stod(m[7]), 0.9) << "R^2";
      }
    }
    if (m[0] == "overall" && m[2] == "max_queue_m") {
      ++checked;
      EXPECT_GT(std::stod(m[11]), 0.7) << "90% coverage";
    }
  }
  EXPECT_EQ(checked, 3);
}

// Where the model is exact the posterior alone is the right interval, for
// the lane-cycles and for the 5-min totals they add up to: a model-generated
// day (night, two peaks that outgrow the cycle), fitted with the defaults.
// synth's count noise is measurement noise, not vehicles, so the delay is
// that of the fitted rate (--realised-delay false). Seeds 11, 12 and 21 read
// 90% coverage 0.84-0.85 (queue), 0.86-0.87 (delay), 0.84-0.85 (5-min) and
// 50% coverage 0.44-0.51 (ACCURACY.md).
TEST(InferNewell, ThePosteriorCoversAModelGeneratedDay) {
  const std::string dir = SynthInferValidate("d2tsc_newell_cover", "--seed 21",
                                             "--realised-delay false");
  ASSERT_FALSE(::testing::Test::HasFailure());
  // ... mape, cover50, cover90, cover80, cover95, posterior_cover50,
  // posterior_cover90 (columns 9-15).
  int checked = 0;
  for (const auto& m : Rows(dir + "/val/metrics.csv")) {
    if (m[0] == "regime" && m[1] == "jammed" && m[3] == "model") {
      // The intervals holding a jam: summed with the lanes' jams
      // independent they covered 0.71 at 90% on this day, 0.67-0.85 on
      // six (ACCURACY.md); coupled, 0.82-0.96 (0.87 here).
      ++checked;
      const double c90 = std::stod(m[15]);
      EXPECT_GE(c90, 0.80) << "jammed 5-min totals over " << m[4];
      EXPECT_LE(c90, 0.99) << "jammed 5-min totals over " << m[4];
    }
    if (m[0] != "overall" || m[3] != "model") continue;
    const double c50 = std::stod(m[14]), c90 = std::stod(m[15]);
    SCOPED_TRACE(m[2] + " over " + m[4]);
    ++checked;
    // 90% and 50% intervals: issue 12's bands, less a few points of slack
    // for one day (the 5-min totals are 288 intervals, correlated).
    EXPECT_GE(c90, m[2] == "interval_delay_veh_s" ? 0.78 : 0.82);
    EXPECT_LE(c90, 0.96);
    EXPECT_GE(c50, 0.36);
    EXPECT_LE(c50, 0.64);
    // The standard error of the reported 90% coverage (column 11), its rows
    // in clusters (columns 27, 28): the day's 16 lanes for lane-cycles, its
    // 24 hours for 5-min totals. Correlated rows err together: not far
    // under the binomial error over the rows, and at most a few points.
    const double cover90 = std::stod(m[11]), se = std::stod(m[27]);
    const int n = std::stoi(m[4]);
    EXPECT_EQ(std::stoi(m[28]), m[2] == "interval_delay_veh_s" ? 24 : 16);
    EXPECT_GE(se, 0.5 * std::sqrt(cover90 * (1 - cover90) / n));
    EXPECT_LT(se, 0.05);
  }
  EXPECT_EQ(checked, 4);
}

TEST_F(InferEndToEnd, BadRowsAreRejectedAndStructuralErrorsStop) {
  const std::string day = dir_ + "/day";
  const std::string bad = dir_ + "/bad";
  std::filesystem::create_directories(bad);
  for (const char* f : {"intersection.json", "flows.csv", "timing.csv"})
    std::filesystem::copy_file(
        day + "/" + f, bad + "/" + f,
        std::filesystem::copy_options::overwrite_existing);
  {
    std::ofstream out(bad + "/counts.csv");
    std::ifstream in(day + "/counts.csv");
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      if (++n == 50) line = line.substr(0, line.rfind(',')) + ",-3";
      out << line << "\n";
    }
  }
  ASSERT_EQ(RunD2tsc("infer " + InferInputs(bad) + " --out " + bad +
                         "/out --iterations 200",
                     bad + "/run.log"),
            0);
  const std::string rejects = Slurp(bad + "/out/rejects.csv");
  EXPECT_NE(rejects.find("counts.csv,50,negative_value,"), std::string::npos)
      << rejects;
  EXPECT_NE(Slurp(bad + "/run.log").find("+ rejected 1 "), std::string::npos);

  std::ofstream(bad + "/counts.csv", std::ios::app) << "oops,N_L,1\n";
  EXPECT_EQ(RunD2tsc("infer " + InferInputs(bad) + " --out " + bad + "/out2",
                     bad + "/run2.log"),
            65);  // data error
  const std::string err = Slurp(bad + "/run2.log");
  EXPECT_NE(err.find("counts.csv:"), std::string::npos) << err;
  EXPECT_NE(err.find("column time_s"), std::string::npos) << err;
  EXPECT_NE(err.find("'oops'"), std::string::npos) << err;
}

TEST_F(InferEndToEnd, HelpExplainsOptionsWithUnitsAndDefaults) {
  ASSERT_EQ(RunD2tsc("infer --help", dir_ + "/help.log"), 0);
  const std::string help = Slurp(dir_ + "/help.log");
  for (const char* opt : {"--chains", "--iterations", "--threads", "--seed",
                          "--paper", "--gp-length-scale", "veh/s", "(=1000)"})
    EXPECT_NE(help.find(opt), std::string::npos) << opt;
  EXPECT_EQ(RunD2tsc("--help", dir_ + "/help2.log"), 0);
  EXPECT_NE(Slurp(dir_ + "/help2.log").find("infer"), std::string::npos);
  EXPECT_EQ(RunD2tsc("infer --chains 0 --intersection a --counts b --flows c "
                     "--timing d --out e",
                     dir_ + "/bad_opt.log"),
            64);  // usage
  EXPECT_NE(Slurp(dir_ + "/bad_opt.log").find("chains"), std::string::npos);
  EXPECT_EQ(RunD2tsc("infer --flow-split greens --intersection a --counts b "
                     "--flows c --timing d --out e",
                     dir_ + "/bad_split.log"),
            64);  // usage, before any file is read
  EXPECT_NE(Slurp(dir_ + "/bad_split.log").find("flow_split"),
            std::string::npos);
}

}  // namespace

namespace {

TEST(InferMethods, CeresAndBothRunAndReportTheOptimum) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / "d2tsc_methods").string();
  std::filesystem::remove_all(dir);
  ASSERT_EQ(RunD2tsc("synth --model paper --out " + dir +
                         "/day --hours 1 --start 27000 --seed 5",
                     dir + ".synth.log"),
            0);
  const std::string in = InferInputs(dir + "/day");
  for (const char* m : {"ceres", "both"}) {
    ASSERT_EQ(RunD2tsc("infer " + in + " --model paper --method " + m +
                           " --out " + dir + "/" + m,
                       dir + "/" + m + ".log"),
              0)
        << Slurp(dir + "/" + m + ".log");
    // The tiny solver's statuses of a converged fit.
    const std::string lc = Slurp(dir + "/" + m + "/lane_cycles.csv");
    EXPECT_TRUE(lc.find("COST_CHANGE_TOO_SMALL") != std::string::npos ||
                lc.find("GRADIENT_TOO_SMALL") != std::string::npos)
        << m;
  }
  // ceres::Solve reports its own termination types.
  ASSERT_EQ(RunD2tsc("infer " + in +
                         " --model paper --method ceres --ceres-solver full " +
                         "--out " + dir + "/full",
                     dir + "/full.log"),
            0)
      << Slurp(dir + "/full.log");
  EXPECT_NE(Slurp(dir + "/full/lane_cycles.csv").find("CONVERGENCE"),
            std::string::npos);
  // In ceres mode the point estimate is the optimum; in both mode the MH
  // mean sits near it on model-generated data for most lane-cycles.
  const std::string both = Slurp(dir + "/both.log");
  EXPECT_NE(both.find("fitted"), std::string::npos);
  const std::string flags = Slurp(dir + "/both/lane_cycles.csv");
  size_t rows = 0, disagree = 0;
  for (size_t p = flags.find("\nN_"); p != std::string::npos;
       p = flags.find('\n', p + 1))
    ++rows;
  for (size_t p = flags.find("methods_disagree"); p != std::string::npos;
       p = flags.find("methods_disagree", p + 1))
    ++disagree;
  EXPECT_GT(rows, 100u);
  EXPECT_LT(disagree, rows / 2);
  EXPECT_EQ(RunD2tsc("infer " + in + " --method nuts --out " + dir + "/x",
                     dir + "/x.log"),
            64);  // usage
}

}  // namespace

// infer --dump-fit-inputs feeds experiments/numpy_peer.py (issue 19's peer
// benchmark): the dump is the same whatever the thread count, the peer's
// port of the density and the queue model matches the C++ at the dump's
// check points (and a changed prior term fails that check), and the peer's
// sampler, run on the same posteriors, agrees with infer's estimates within
// Monte Carlo error.
TEST(InferNewell, DumpFeedsTheNumpyPeer) {
  const char* source = std::getenv("D2TSC_SOURCE_DIR");
  ASSERT_NE(source, nullptr);
  const std::string peer =
      "/usr/bin/python3 " + std::string(source) + "/experiments/numpy_peer.py";
  const std::string dir =
      (std::filesystem::temp_directory_path() / "d2tsc_numpy_peer_e2e")
          .string();
  std::filesystem::remove_all(dir);
  ASSERT_EQ(RunD2tsc("synth --out " + dir +
                         "/day --hours 1.5 --start 25200 "
                         "--seed 3",
                     dir + ".synth.log"),
            0);
  for (int threads : {1, 2})
    ASSERT_EQ(RunD2tsc("infer " + InferInputs(dir + "/day") + " --out " + dir +
                           "/est" + std::to_string(threads) + " --threads " +
                           std::to_string(threads) + " --dump-fit-inputs " +
                           dir + "/dump" + std::to_string(threads) + ".jsonl",
                       dir + ".infer.log"),
              0)
        << Slurp(dir + ".infer.log");
  const std::string dump = Slurp(dir + "/dump1.jsonl");
  EXPECT_EQ(dump, Slurp(dir + "/dump2.jsonl"));
  // The paper's model has no such fits: refused, naming the field.
  EXPECT_EQ(RunD2tsc("infer " + InferInputs(dir + "/day") + " --out " + dir +
                         "/paper --model paper --dump-fit-inputs " + dir +
                         "/paper.jsonl",
                     dir + "/paper.log"),
            64);
  EXPECT_NE(Slurp(dir + "/paper.log").find("fit_input_dump"),
            std::string::npos);
  int fitted = 0, records = 0;
  for (const auto& r : Rows(dir + "/est1/lane_cycles.csv"))
    fitted += r[8] == "ok";
  std::istringstream lines(dump);
  for (std::string line; std::getline(lines, line);)
    records += line.find("\"lane\":") != std::string::npos;
  EXPECT_GE(records, 0.95 * fitted);
  EXPECT_LE(records, fitted);
  EXPECT_GT(fitted, 300);

  EXPECT_EQ(
      RunShell(peer + " " + dir + "/dump1.jsonl --check", dir + "/check.log"),
      0)
      << Slurp(dir + "/check.log");
  // One record's cycle flow moved by a vehicle: the check must see it.
  std::string changed = dump;
  const size_t from = changed.find("\"flow\":[") + 8;
  ASSERT_NE(from, std::string::npos + 8);
  const size_t to = changed.find(',', from);
  changed.replace(from, to - from,
                  std::to_string(std::stod(changed.substr(from)) + 1.0));
  std::ofstream(dir + "/changed.jsonl") << changed;
  EXPECT_EQ(RunShell(peer + " " + dir + "/changed.jsonl --check",
                     dir + "/changed.log"),
            1)
      << Slurp(dir + "/changed.log");

  ASSERT_EQ(RunShell(peer + " " + dir + "/dump1.jsonl --limit 200 --out " +
                         dir + "/peer.csv",
                     dir + "/peer.log"),
            0)
      << Slurp(dir + "/peer.log");
  // lane,start_s,v_n_mean,...: delay_mean is column 2 + 3 x 7, delay_sd
  // the next; infer's delay mean and sd are columns 37 and 38.
  auto key = [](const std::string& lane, const std::string& start) {
    return std::make_pair(lane, std::llround(std::stod(start) * 1000.0));
  };
  std::map<std::pair<std::string, long long>, std::vector<std::string>> cpp;
  for (const auto& r : Rows(dir + "/est1/lane_cycles.csv"))
    if (r[8] == "ok") cpp[key(r[0], r[1])] = r;
  int compared = 0, close = 0;
  for (const auto& r : Rows(dir + "/peer.csv")) {
    const auto it = cpp.find(key(r[0], r[1]));
    if (it == cpp.end()) continue;
    ++compared;
    const double mine = std::stod(r[23]), theirs = std::stod(it->second[37]);
    const double sd = std::stod(it->second[38]);
    close += std::abs(mine - theirs) <= 0.25 * sd + 1e-9;
  }
  EXPECT_EQ(compared, 200);
  EXPECT_GE(close, 0.9 * compared) << close << " of " << compared;
}
