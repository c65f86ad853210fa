#include "rl/offline_learner.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "estimation/io/input_error.h"
#include "estimation/io/test_files.h"
#include "rl/losses.h"
#include "rl/plan_action.h"

namespace d2tsc {
namespace {

double Item(const torch::Tensor& t) { return t.item<double>(); }
torch::Tensor T(std::vector<float> v) { return torch::tensor(v); }

TEST(LossesTest, SqlValueLossMatchesTheHandWorkedValue) {
  // alpha 0.01: x = -0.03 gives 1 + x/2a = -0.5 (indicator off): 0 + 3;
  // x = 0.01 gives 1.5: 2.25 - 1 = 1.25. Mean 2.125.
  EXPECT_NEAR(Item(rl::SqlValueLoss(T({-0.03f, 0.01f}), 0.01)), 2.125, 1e-5);
}

TEST(LossesTest, SqlPolicyWeightsOfThePaperAndOfTheOfficialCode) {
  const torch::Tensor x = T({-0.03f, 0.01f});
  const torch::Tensor paper = rl::SqlPolicyWeight(x, 0.01, false);
  EXPECT_NEAR(paper[0].item<double>(), 0.0, 1e-7);
  EXPECT_NEAR(paper[1].item<double>(), 1.5, 1e-6);
  const torch::Tensor code = rl::SqlPolicyWeight(x, 0.01, true);
  EXPECT_NEAR(code[0].item<double>(), 0.0, 1e-7);
  EXPECT_NEAR(code[1].item<double>(), 0.01, 1e-7);
}

TEST(LossesTest, ExpectileAdvantageTd3BcAndCql) {
  // tau 0.7: u = -1 weighs 0.3, u = 2 weighs 0.7 x 4: mean (0.3 + 2.8) / 2.
  EXPECT_NEAR(Item(rl::ExpectileLoss(T({-1.0f, 2.0f}), 0.7)), 1.55, 1e-6);
  const torch::Tensor w = rl::AdvantageWeight(T({0.0f, 1.0f, 10.0f}), 3, 100);
  EXPECT_NEAR(w[0].item<double>(), 1.0, 1e-6);
  EXPECT_NEAR(w[1].item<double>(), std::exp(3.0), 1e-3);
  EXPECT_NEAR(w[2].item<double>(), 100.0, 1e-4);
  // Q = (1, 3): lambda = 2.5 / 2; -1.25 * 2 + mean(|d|^2) with d rows
  // (0.1, 0) and (0, 0.2): (0.01 + 0.04) / 2 = 0.025.
  const torch::Tensor pa = torch::tensor({{0.6f, 0.4f}, {0.3f, 0.7f}});
  const torch::Tensor da = torch::tensor({{0.5f, 0.4f}, {0.3f, 0.5f}});
  EXPECT_NEAR(Item(rl::Td3BcActorLoss(T({1.0f, 3.0f}), pa, da, 2.5)),
              -2.5 + 0.025, 1e-5);
  // logsumexp(0, log 3) = log 4; minus Q_data 1; one row.
  const torch::Tensor qs =
      torch::tensor({{0.0f, static_cast<float>(std::log(3.0))}});
  EXPECT_NEAR(Item(rl::CqlPenalty(qs, T({1.0f}))), std::log(4.0) - 1, 1e-5);
}

// A bandit: one state, two clusters of plans; A pays 1 more than B.
// Actions (c, y_1, y_2): A = (0.3, 0.7, 0.3), B = (0.7, 0.3, 0.7).
OfflineDataset Bandit(int n, std::uint64_t seed) {
  OfflineDataset d;
  d.state_names = {"f1", "f2"};
  d.action_names = {"cycle", "green_share_1", "green_share_2"};
  d.state_size = 2;
  d.action_size = 3;
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> jitter(0.0f, 0.02f);
  for (int i = 0; i < n; ++i) {
    const bool a = i % 2 == 0;
    const float c = (a ? 0.3f : 0.7f) + jitter(rng);
    const float y1 = (a ? 0.7f : 0.3f) + jitter(rng);
    d.day.push_back(i % 3);
    d.decision_s.push_back(300.0 * i);
    for (float v : {1.0f, 2.0f}) {
      d.state.push_back(v);
      d.next_state.push_back(v);
    }
    for (float v : {c, y1, 1 - y1}) d.action.push_back(v);
    d.reward.push_back(a ? 1.0f : 0.0f);
  }
  d.ComputeStatistics();
  return d;
}

OfflineLearnerConfig BanditConfig(OfflineAlgorithm algo) {
  OfflineLearnerConfig c;
  c.algorithm = algo;
  c.net.hidden = 64;
  c.net.learning_rate = 1e-3;
  c.net.batch_size = 64;
  c.net.discount = 0.0;  // a bandit
  c.seed = 3;
  return c;
}

TEST(OfflineLearnerTest, SqlFindsTheBestInSampleActionWhileBcImitatesTheMix) {
  const OfflineDataset d = Bandit(400, 1);
  OfflineLearner sql(d, BanditConfig(OfflineAlgorithm::kSql));
  OfflineLearner bc(d, BanditConfig(OfflineAlgorithm::kBc));
  for (int i = 0; i < 1500; ++i) {
    sql.Step();
    bc.Step();
  }
  const std::vector<double> s = {1.0, 2.0};
  const std::vector<double> a_sql = sql.Act(s), a_bc = bc.Act(s);
  EXPECT_NEAR(a_sql[0], 0.3, 0.05);
  EXPECT_NEAR(a_sql[1], 0.7, 0.05);
  // The Gaussian over z fitted to both clusters sits between them.
  EXPECT_NEAR(a_bc[0], 0.5, 0.08);
  EXPECT_NEAR(a_bc[1], 0.5, 0.08);
  // SQL puts more density on A than on B; BC about the same on both.
  const std::vector<double> A = {0.3, 0.7, 0.3}, B = {0.7, 0.3, 0.7};
  EXPECT_GT(sql.LogProb(s, A), sql.LogProb(s, B) + 5);
  EXPECT_NEAR(bc.LogProb(s, A), bc.LogProb(s, B), 1.0);
}

TEST(OfflineLearnerTest, EveryAlgorithmTrainsWithFiniteLossesAndFeasiblePlans) {
  const OfflineDataset d = Bandit(200, 2);
  const Intersection x =
      ParseIntersection(testing::kTwoLaneJson, "two-lane");  // 2 phases
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 3.0);
  for (OfflineAlgorithm algo :
       {OfflineAlgorithm::kSql, OfflineAlgorithm::kIql,
        OfflineAlgorithm::kTd3Bc, OfflineAlgorithm::kCql,
        OfflineAlgorithm::kBc}) {
    OfflineLearnerConfig c = BanditConfig(algo);
    c.net.hidden = 32;
    OfflineLearner learner(d, c);
    for (int i = 0; i < 50; ++i) {
      const TrainStepLosses l = learner.Step();
      EXPECT_TRUE(std::isfinite(l.policy) || algo == OfflineAlgorithm::kTd3Bc)
          << OfflineAlgorithmName(algo);
      if (algo != OfflineAlgorithm::kBc) {
        EXPECT_TRUE(std::isfinite(l.q));
      }
    }
    // Far outside the data too: the action stays on the plan set.
    for (int k = 0; k < 50; ++k) {
      const std::vector<double> a =
          learner.Act({normal(rng) * 10, normal(rng) * 10});
      ASSERT_EQ(a.size(), 3u);
      EXPECT_GT(a[0], 0.0);
      EXPECT_LT(a[0], 1.0);
      EXPECT_GT(a[1], 0.0);
      EXPECT_GT(a[2], 0.0);
      EXPECT_NEAR(a[1] + a[2], 1.0, 1e-5);
      const TimingPlan p = ActionToPlan(x, a);
      EXPECT_GE(p.green_s[0], x.limits.min_green_s);
      EXPECT_GE(p.green_s[1], x.limits.min_green_s);
      EXPECT_LE(p.cycle_s, x.limits.max_cycle_s);
    }
  }
}

// The density of the plan set integrates to 1: midpoint rule over (c, y_1)
// in (0, 1)^2 for an untrained policy.
TEST(OfflineLearnerTest, LogProbIsAnExactDensityOnThePlanSet) {
  const OfflineDataset d = Bandit(20, 3);
  OfflineLearnerConfig c = BanditConfig(OfflineAlgorithm::kBc);
  c.net.hidden = 16;
  OfflineLearner learner(d, c);
  const int n = 200;
  double sum = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double cc = (i + 0.5) / n, y = (j + 0.5) / n;
      sum += std::exp(learner.LogProb({1.0, 2.0}, {cc, y, 1 - y}));
    }
  EXPECT_NEAR(sum / (n * n), 1.0, 0.02);
}

// CQL's Lagrangian form on the bandit. The weight is the dual variable of
// "gap <= target": with a target the gap never reaches (the bandit's stays
// below 1) it falls from its start; started near zero under a tight target,
// the critics' gap exceeds it early on and the weight grows. With the
// slack target the policy still executes the paying plan A of the data.
TEST(OfflineLearnerTest, CqlLagrangianWeightFollowsItsConstraint) {
  const OfflineDataset d = Bandit(400, 1);
  OfflineLearnerConfig c = BanditConfig(OfflineAlgorithm::kCql);
  c.cql.sampled_actions = 4;
  c.cql.importance_sampling = true;
  c.cql.policy_warmup = 0;
  c.cql.penalty = 1.0;
  c.cql.target_gap = 5.0;
  OfflineLearner slack(d, c);
  c.cql.penalty = 1e-3;
  c.cql.target_gap = 0.01;
  OfflineLearner tight(d, c);
  double gap = 0;
  for (int i = 0; i < 1500; ++i) {
    const TrainStepLosses l = slack.Step();
    if (i >= 1400) gap += l.cql_gap / 100;
    if (i < 400) tight.Step();
  }
  EXPECT_LT(gap, 1.0);
  // The log-weight is the last parameter (LearnerState::Networks).
  EXPECT_LT(slack.Parameters().back(), std::log(1.0) - 0.5);
  EXPECT_GT(tight.Parameters().back(), std::log(1e-3) + 0.2);
  const std::vector<double> a = slack.Act({1.0, 2.0});
  EXPECT_NEAR(a[0], 0.3, 0.08);
  EXPECT_NEAR(a[1], 0.7, 0.08);
}

// During the warm-up the policy clones the data, whatever the critics say:
// a run that is all warm-up sits between the two clusters, as BC does, and
// the same run without it goes to the paying plan.
TEST(OfflineLearnerTest, CqlPolicyWarmupClonesTheData) {
  const OfflineDataset d = Bandit(400, 1);
  OfflineLearnerConfig c = BanditConfig(OfflineAlgorithm::kCql);
  c.cql.sampled_actions = 4;
  c.cql.penalty = 5.0;
  c.cql.policy_warmup = 1500;
  OfflineLearner warm(d, c);
  c.cql.policy_warmup = 0;
  OfflineLearner cold(d, c);
  for (int i = 0; i < 1500; ++i) {
    warm.Step();
    cold.Step();
  }
  const std::vector<double> s = {1.0, 2.0};
  EXPECT_NEAR(warm.Act(s)[0], 0.5, 0.08);
  EXPECT_NEAR(warm.Act(s)[1], 0.5, 0.08);
  EXPECT_NEAR(cold.Act(s)[0], 0.3, 0.08);
  EXPECT_NEAR(cold.Act(s)[1], 0.7, 0.08);
}

TEST(OfflineLearnerTest, ResumeEqualsAnUninterruptedRun) {
  const OfflineDataset d = Bandit(100, 4);
  // The last entry: CQL with the learnt weight, importance sampling and a
  // warm-up that ends between the checkpoint and the end.
  int run = 0;
  for (OfflineAlgorithm algo :
       {OfflineAlgorithm::kSql, OfflineAlgorithm::kIql,
        OfflineAlgorithm::kTd3Bc, OfflineAlgorithm::kCql, OfflineAlgorithm::kBc,
        OfflineAlgorithm::kCql}) {
    OfflineLearnerConfig c = BanditConfig(algo);
    c.net.hidden = 16;
    c.net.batch_size = 8;
    if (++run == 6) {
      c.cql.target_gap = 1.0;
      c.cql.importance_sampling = true;
      c.cql.policy_warmup = 15;
    }
    const std::string dir = testing::ScratchDir() + "/" +
                            OfflineAlgorithmName(algo) + std::to_string(run);
    OfflineLearner straight(d, c);
    for (int i = 0; i < 10; ++i) straight.Step();
    straight.Save(dir);
    for (int i = 0; i < 11; ++i) straight.Step();
    OfflineLearner resumed(d, c);
    resumed.Load(dir);
    EXPECT_EQ(resumed.step(), 10);
    for (int i = 0; i < 11; ++i) resumed.Step();
    EXPECT_EQ(straight.Parameters(), resumed.Parameters())
        << OfflineAlgorithmName(algo);
    // The config saved next to the checkpoint reads back.
    OfflinePolicy policy(dir);
    EXPECT_EQ(policy.config().algorithm, algo);
    EXPECT_EQ(policy.config().net.hidden, 16);
  }
}

// The field Validate names, or "" when the config is valid.
std::string InvalidField(const OfflineLearnerConfig& c) {
  try {
    c.Validate();
  } catch (const OptionError& e) {
    return e.field();
  }
  return "";
}

TEST(OfflineLearnerConfigTest, ValidateNamesTheField) {
  OfflineLearnerConfig c;
  EXPECT_EQ(InvalidField(c), "");
  c.sql.alpha = 0;
  EXPECT_EQ(InvalidField(c), "sql.alpha");
  EXPECT_THROW(ParseOfflineAlgorithm("dqn"), OptionError);
  c = OfflineLearnerConfig();
  c.cql.target_gap = -1;
  EXPECT_EQ(InvalidField(c), "cql.target_gap");
  c = OfflineLearnerConfig();
  c.cql.target_gap = 1;
  c.cql.penalty = 0;  // the learnt weight's start must be positive
  EXPECT_EQ(InvalidField(c), "cql.penalty");
  c = OfflineLearnerConfig();
  c.train_days = {5};
  EXPECT_THROW(OfflineLearner(Bandit(10, 1), c), OptionError);  // no day 5
}

// The test binary links OpenBLAS first, as d2tsc-torch and rl_benchmark do:
// Debian's Ceres would otherwise bring ATLAS's sgemm_ to torch.
TEST(BlasLibraryTest, TorchMultipliesWithOpenBlas) {
  EXPECT_NE(BlasLibrary().find("openblas"), std::string::npos) << BlasLibrary();
}

// The executed plan is part of the checkpoint, and old checkpoints without
// it executed the median.
TEST(OfflineLearnerConfigTest, ActionSummaryRoundTripsAndDefaultsToMedian) {
  OfflineLearnerConfig c;
  c.action = PlanSummary::kMode;
  EXPECT_EQ(OfflineLearnerConfig::FromJson(c.ToJson(), "x").action,
            PlanSummary::kMode);
  std::string old = OfflineLearnerConfig().ToJson();
  const size_t at = old.find("  \"action\": \"median\",\n");
  ASSERT_NE(at, std::string::npos) << old;
  old.erase(at, std::string("  \"action\": \"median\",\n").size());
  EXPECT_EQ(OfflineLearnerConfig::FromJson(old, "x").action,
            PlanSummary::kMedian);
  std::string bad = c.ToJson();
  bad.replace(bad.find("\"mode\""), 6, "\"peak\"");
  try {
    OfflineLearnerConfig::FromJson(bad, "cfg.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cfg.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("action"), std::string::npos);
  }
}

// CQL's options round-trip, and a checkpoint from before them reads as
// what it ran: the fixed weight, the plain log-sum-exp, no warm-up.
TEST(OfflineLearnerConfigTest, CqlOptionsRoundTripAndOldCheckpointsReadAsRun) {
  OfflineLearnerConfig c;
  c.cql.target_gap = 2.5;
  c.cql.importance_sampling = !c.cql.importance_sampling;
  c.cql.policy_warmup = 1234;
  c.cql.uniform_z_box = 3.5;
  const OfflineLearnerConfig back =
      OfflineLearnerConfig::FromJson(c.ToJson(), "x");
  EXPECT_EQ(back.cql.target_gap, 2.5);
  EXPECT_EQ(back.cql.importance_sampling, c.cql.importance_sampling);
  EXPECT_EQ(back.cql.policy_warmup, 1234);
  EXPECT_EQ(back.cql.uniform_z_box, 3.5);
  nlohmann::json old = nlohmann::json::parse(c.ToJson());
  for (const char* key :
       {"target_gap", "importance_sampling", "policy_warmup", "uniform_z_box"})
    ASSERT_EQ(old.at("cql").erase(key), 1u) << key;
  const OfflineLearnerConfig before =
      OfflineLearnerConfig::FromJson(old.dump(), "x");
  EXPECT_EQ(before.cql.target_gap, 0.0);
  EXPECT_FALSE(before.cql.importance_sampling);
  EXPECT_EQ(before.cql.policy_warmup, 0);
  EXPECT_EQ(before.cql.uniform_z_box, 0.0);
}

}  // namespace
}  // namespace d2tsc
