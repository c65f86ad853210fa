// End-to-end run of the offline RL pipeline on one simulated hour per day:
// simulate -> infer -> dataset -> train -> evaluate, and the audit that
// the closed loop feeds a policy the same state the dataset trained it on.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "tests/d2tsc_runner.h"

namespace {

using d2tsc::testing::ExpectFeasibleScenarioPlans;
using d2tsc::testing::InferInputs;
using d2tsc::testing::Records;
using d2tsc::testing::RunD2tsc;
using d2tsc::testing::Slurp;

double Num(const std::map<std::string, std::string>& r, const std::string& c) {
  const auto it = r.find(c);
  if (it == r.end()) ADD_FAILURE() << "no column " << c;
  return it == r.end() ? NAN : std::stod(it->second);
}

class RlEndToEnd : public ::testing::Test {
 protected:
  static void Run(const std::string& args, const std::string& name) {
    ASSERT_EQ(RunD2tsc(args, dir_ + "/" + name + ".log"), 0)
        << args << "\n"
        << Slurp(dir_ + "/" + name + ".log");
  }
  static void SetUpTestSuite() {
    dir_ = (std::filesystem::temp_directory_path() / "d2tsc_rl_e2e").string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    const std::string scen = " --scenario " + dir_ + "/scenario";
    Run("scenario --out " + dir_ + "/scenario", "scenario");
    // Two historical hours of the morning peak under two behaviour
    // controllers, labelled by infer.
    const char* controller[] = {"", "balance", "webster"};
    for (int d : {1, 2}) {
      const std::string day = dir_ + "/day" + std::to_string(d);
      Run("simulate" + scen + " --day " + std::to_string(d) +
              " --begin 7 --hours 8 --controller " + controller[d] + " --out " +
              day,
          "sim" + std::to_string(d));
      Run("infer " + InferInputs(day) + " --out " + day + "/est",
          "infer" + std::to_string(d));
    }
    Run("dataset --data " + dir_ + "/day1 --estimates " + dir_ +
            "/day1/est --day 1 --data " + dir_ + "/day2 --estimates " + dir_ +
            "/day2/est --day 2 --out " + dir_ + "/ds",
        "dataset");
    Run("train --algo sql --dataset " + dir_ +
            "/ds --steps 300 --seed 3 --hidden 32 --batch 64 --log-every 100"
            " --checkpoint-every 150 --out " +
            dir_ + "/sql",
        "train");
    // Held-out day 3.
    Run("evaluate --policy " + dir_ + "/sql --baseline fixed" + scen +
            " --days 3 --begin 7 --hours 8 --out " + dir_ + "/eval",
        "evaluate");
  }
  static std::string dir_;
};
std::string RlEndToEnd::dir_;

TEST_F(RlEndToEnd, DatasetRewardsAreTheEstimatesNotTheTruth) {
  const auto tr = Records(dir_ + "/ds/transitions.csv");
  std::map<int, int> per_day;
  int compared = 0;
  for (int d : {1, 2}) {
    const std::string day = dir_ + "/day" + std::to_string(d);
    std::map<long long, double> estimate, truth;
    for (const auto& r : Records(day + "/est/rewards.csv"))
      estimate[std::llround(Num(r, "interval_start_s"))] =
          Num(r, "reward_flow_weighted_mean");
    for (const auto& r : Records(day + "/truth_intervals.csv"))
      truth[std::llround(Num(r, "interval_start_s"))] =
          Num(r, "total_delay_veh_s");
    for (const auto& r : tr) {
      if (Num(r, "day") != d) continue;
      ++per_day[d];
      // The transition at T rewards the interval [T, T + 5 min) it governs.
      const long long T = std::llround(Num(r, "decision_s"));
      ASSERT_TRUE(estimate.count(T)) << T;
      EXPECT_NEAR(Num(r, "reward"), -estimate[T],
                  1e-4 * std::max(1.0, estimate[T]));
      ASSERT_TRUE(truth.count(T)) << T;
      EXPECT_NE(Num(r, "reward"), -truth[T]);
      ++compared;
    }
  }
  // 12 intervals a day; the first has no previous interval for its state
  // and the last no next state.
  EXPECT_GE(per_day[1], 9);
  EXPECT_GE(per_day[2], 9);
  EXPECT_EQ(compared, static_cast<int>(tr.size()));
}

// The control: the same transitions with rewards from ground truth, and the
// dataset says where its rewards came from.
TEST_F(RlEndToEnd, TheTruthRewardControlIsLabelledAndPairsTheSameDecisions) {
  Run("dataset --truth-rewards --data " + dir_ + "/day1 --day 1 --data " +
          dir_ + "/day2 --day 2 --out " + dir_ + "/ds_truth",
      "dataset_truth");
  EXPECT_NE(Slurp(dir_ + "/ds_truth/dataset.json")
                .find("\"reward_source\": \"truth\""),
            std::string::npos);
  EXPECT_NE(
      Slurp(dir_ + "/ds/dataset.json").find("\"reward_source\": \"infer\""),
      std::string::npos);
  const auto inferred = Records(dir_ + "/ds/transitions.csv");
  const auto truth = Records(dir_ + "/ds_truth/transitions.csv");
  ASSERT_EQ(inferred.size(), truth.size());
  int differ = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_EQ(Num(truth[i], "decision_s"), Num(inferred[i], "decision_s"));
    EXPECT_EQ(Num(truth[i], "a_cycle"), Num(inferred[i], "a_cycle"));
    EXPECT_LT(Num(truth[i], "reward"), 0);
    differ += Num(truth[i], "reward") != Num(inferred[i], "reward");
  }
  EXPECT_GT(differ, 0);
}

TEST_F(RlEndToEnd, TrainingLogsFiniteLossesAndACheckpointWithItsConfig) {
  const auto log = Records(dir_ + "/sql/train_log.csv");
  ASSERT_EQ(log.size(), 3u);
  for (size_t i = 0; i < log.size(); ++i) {
    EXPECT_EQ(Num(log[i], "step"), 100.0 * (i + 1));
    for (const char* c : {"value_loss", "q_loss", "policy_loss", "steps_per_s"})
      EXPECT_TRUE(std::isfinite(Num(log[i], c))) << c;
  }
  const std::string config = Slurp(dir_ + "/sql/config.json");
  EXPECT_NE(config.find("\"sql\""), std::string::npos) << config;
  EXPECT_NE(Slurp(dir_ + "/sql/trainer_state.json").find("\"step\": 300"),
            std::string::npos);
  // Trained on OpenBLAS, not on the ATLAS that Debian's Ceres pulls in (2.5x
  // slower steps): the log says which BLAS served torch.
  EXPECT_NE(Slurp(dir_ + "/train.log").find("(BLAS /"), std::string::npos);
  EXPECT_NE(Slurp(dir_ + "/train.log").find("openblas"), std::string::npos)
      << Slurp(dir_ + "/train.log");
}

TEST_F(RlEndToEnd, EvaluationTotalsAreTheGroundTruthOfEachRun) {
  const auto ev = Records(dir_ + "/eval/evaluation.csv");
  ASSERT_EQ(ev.size(), 2u);
  std::set<std::string> seen;
  for (const auto& r : ev) {
    const std::string name = r.at("controller");
    seen.insert(name);
    EXPECT_EQ(Num(r, "day"), 3);
    EXPECT_EQ(Num(r, "exit_code"), 0);
    double delay = 0, queue = 0, served = 0;
    for (const auto& t :
         Records(dir_ + "/eval/" + name + "/day3/truth_intervals.csv")) {
      delay += Num(t, "total_delay_veh_s");
      queue += Num(t, "sum_max_queue_m");
      served += Num(t, "served_veh");
    }
    EXPECT_GT(delay, 0);
    EXPECT_GT(served, 1000);  // a peak hour through 17 lanes
    EXPECT_NEAR(Num(r, "total_delay_veh_s"), delay, 1e-5 * delay);
    EXPECT_NEAR(Num(r, "total_queue_m"), queue, 1e-5 * queue);
    EXPECT_EQ(Num(r, "served_veh"), served);
  }
  EXPECT_EQ(seen, (std::set<std::string>{"policy_sql", "fixed"}));
  const std::string table = Slurp(dir_ + "/evaluate.log");
  EXPECT_NE(table.find("policy_sql"), std::string::npos) << table;
  EXPECT_NE(table.find("fixed"), std::string::npos) << table;
}

TEST_F(RlEndToEnd, ThePolicyRunsFeasiblePlans) {
  ExpectFeasibleScenarioPlans(dir_ + "/eval/policy_sql/day3/timing.csv");
}

// Train-serve skew audit: label the policy's own day and build its dataset;
// every state the dataset holds must be the state the policy saw in the
// closed loop at that decision, and its action the plan the policy chose.
TEST_F(RlEndToEnd, TheClosedLoopFeedsThePolicyTheDatasetsState) {
  const std::string day = dir_ + "/eval/policy_sql/day3";
  Run("infer " + InferInputs(day) + " --out " + day + "/est", "infer3");
  Run("dataset --data " + day + " --estimates " + day + "/est --day 3 --out " +
          day + "/ds",
      "dataset3");
  std::map<long long, std::map<std::string, std::string>> decided;
  for (const auto& r : Records(day + "/policy_decisions.csv"))
    decided[std::llround(Num(r, "decision_s"))] = r;
  const auto tr = Records(day + "/ds/transitions.csv");
  ASSERT_GE(tr.size(), 9u);
  for (const auto& r : tr) {
    const long long T = std::llround(Num(r, "decision_s"));
    ASSERT_TRUE(decided.count(T)) << T;
    const auto& p = decided[T];
    int states = 0;
    for (const auto& [col, value] : r) {
      if (col.rfind("s_", 0) != 0) continue;
      ++states;
      const double v = std::stod(value);
      EXPECT_NEAR(v, Num(p, col), 1e-5 * std::max(1.0, std::abs(v)))
          << col << " at " << T;
    }
    EXPECT_GT(states, 17);
    // The plan that ran, encoded: c = (cycle - 60) / 120.
    EXPECT_NEAR(Num(r, "a_cycle"), (Num(p, "cycle_s") - 60) / 120, 1.5e-3) << T;
    const double spare = Num(p, "cycle_s") - 4 * 5 - 4 * 10;
    for (int k = 1; k <= 4; ++k) {
      const std::string g = "green_s_" + std::to_string(k);
      EXPECT_NEAR(Num(r, "a_green_share_" + std::to_string(k)),
                  (Num(p, g) - 10) / spare, 2e-3)
          << g << " at " << T;
    }
  }
}

TEST_F(RlEndToEnd, AMissingPolicyIsAClearError) {
  const std::string log = dir_ + "/missing.log";
  EXPECT_EQ(RunD2tsc("simulate --scenario " + dir_ +
                         "/scenario --day 3 --hours 0.1 --policy " + dir_ +
                         "/no_such_policy --out " + dir_ + "/missing",
                     log),
            66);  // an input that cannot be opened
  EXPECT_NE(Slurp(log).find("no_such_policy"), std::string::npos) << Slurp(log);
}

// CQL's options reach the checkpoint's config (the penalty sample count is
// a cost knob, BENCHMARKS.md), the log carries the penalty's gap and
// weight, and a count below one names the field.
TEST_F(RlEndToEnd, CqlOptionsReachTheConfigAndAreChecked) {
  Run("train --algo cql --cql-actions 3 --cql-penalty 7 --cql-target-gap 0.5 "
      "--cql-importance-sampling true --cql-uniform-z-box 3 "
      "--cql-policy-warmup 2 --cql-entropy 0.05 --dataset " +
          dir_ + "/ds --steps 4 --log-every 2 --hidden 16 --batch 16 --out " +
          dir_ + "/cql3",
      "cql3");
  const std::string config = Slurp(dir_ + "/cql3/config.json");
  for (const char* field :
       {"\"sampled_actions\": 3", "\"penalty\": 7.0", "\"target_gap\": 0.5",
        "\"importance_sampling\": true", "\"uniform_z_box\": 3.0",
        "\"policy_warmup\": 2", "\"entropy\": 0.05"})
    EXPECT_NE(config.find(field), std::string::npos) << field << config;
  const auto rows = Records(dir_ + "/cql3/train_log.csv");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) {
    EXPECT_TRUE(std::isfinite(Num(row, "cql_gap")));
    EXPECT_GT(Num(row, "cql_weight"), 0.0);
  }
  const std::string log = dir_ + "/cql0.log";
  EXPECT_EQ(RunD2tsc("train --algo cql --cql-actions 0 --dataset " + dir_ +
                         "/ds --steps 4 --out " + dir_ + "/cql0",
                     log),
            64);  // usage
  EXPECT_NE(Slurp(log).find("cql.sampled_actions"), std::string::npos)
      << Slurp(log);
}

TEST_F(RlEndToEnd, TwoPoliciesWithOneNameAreAnError) {
  const std::string log = dir_ + "/same_name.log";
  EXPECT_EQ(RunD2tsc("evaluate --policy " + dir_ + "/sql --policy " + dir_ +
                         "/other/policy_sql/ --scenario " + dir_ +
                         "/scenario --days 3 --out " + dir_ + "/same_name",
                     log),
            64);  // usage
  EXPECT_NE(Slurp(log).find("two policies are named policy_sql"),
            std::string::npos)
      << Slurp(log);
}

// The CSV outputs of dataset, train (its appended log too) and evaluate
// read with pandas' defaults.
TEST_F(RlEndToEnd, EveryCsvOutputReadsWithPandasDefaults) {
  bool ok = false;
  const std::string report = d2tsc::testing::PandasReadsEveryCsv(
      {dir_ + "/day1", dir_ + "/day1/est", dir_ + "/ds", dir_ + "/sql",
       dir_ + "/eval"},
      dir_, &ok);
  EXPECT_TRUE(ok) << report;
}

// d2tsc itself does not load LibTorch: train runs in d2tsc-torch beside
// it, and without that binary the command fails naming it (exit 71), not
// with a loader error or a crash.
TEST_F(RlEndToEnd, TrainRunsInTheTorchBinaryBesideD2tsc) {
  EXPECT_EQ(d2tsc::testing::RunShell(
                "ldd " + std::string(D2TSC_BINARY) + " | grep -c libtorch",
                dir_ + "/ldd.log"),
            1)  // grep -c finds none
      << Slurp(dir_ + "/ldd.log");
  const std::string alone = dir_ + "/alone";
  std::filesystem::create_directories(alone);
  std::filesystem::copy_file(D2TSC_BINARY, alone + "/d2tsc",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_EQ(d2tsc::testing::RunShell(alone + "/d2tsc train --help",
                                     alone + "/train.log"),
            71);
  EXPECT_NE(Slurp(alone + "/train.log").find("d2tsc-torch"), std::string::npos)
      << Slurp(alone + "/train.log");
  // Beside it, the same command runs.
  EXPECT_EQ(RunD2tsc("train --help", dir_ + "/train_help.log"), 0)
      << Slurp(dir_ + "/train_help.log");
}

}  // namespace
