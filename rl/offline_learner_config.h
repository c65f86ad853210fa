// OfflineLearnerConfig: everything that defines a training run of the
// offline learners (DESIGN.md §13): the algorithm, the network sizes and
// each learner's hyperparameters, and the seed. It is written to a
// checkpoint's config.json and read back to deploy the policy, so it needs
// no LibTorch.
#ifndef D2TSC_RL_OFFLINE_LEARNER_CONFIG_H_
#define D2TSC_RL_OFFLINE_LEARNER_CONFIG_H_

#include <cstdint>
#include <string>
#include <vector>

namespace d2tsc {

enum class OfflineAlgorithm { kSql, kIql, kTd3Bc, kCql, kBc };
const char* OfflineAlgorithmName(OfflineAlgorithm a);
// "sql", "iql", "td3bc", "cql", "bc"; throws OptionError("algo") otherwise.
OfflineAlgorithm ParseOfflineAlgorithm(const std::string& name);

struct NetworkConfig {
  int hidden = 256;              // units per hidden layer (paper: 256)
  int layers = 2;                // hidden layers of every MLP (paper: 2)
  double learning_rate = 3e-5;   // Adam, every network (paper: 3e-5)
  int batch_size = 256;          // transitions per step
  double discount = 0.99;        // gamma
  double target_update = 0.005;  // Polyak rate of the target Q networks
  // Rewards are standardised, then shifted by this (the paper: N(5, 1)).
  double reward_offset = 5.0;
  double log_std_min = -5.0;  // policy log-std clamp
  double log_std_max = 1.0;
};

struct SqlConfig {
  double alpha = 0.01;  // regularisation weight (paper: 0.01)
  // Policy weight max(Q - V, 0) of the official code instead of the paper's
  // (1 + (Q - V) / 2 alpha)_+.
  bool official_policy_weight = false;
  double noise_sd = 0.01;     // state augmentation in the V and Q losses
  double noise_clip = 0.025;  // |noise| clip
};

struct IqlConfig {
  double expectile = 0.7;     // tau of the value regression
  double temperature = 3.0;   // beta of the advantage weights
  double max_weight = 100.0;  // cap of exp(beta (Q - V))
};

struct Td3BcConfig {
  double alpha = 2.5;         // lambda = alpha / mean |Q|
  int policy_delay = 2;       // critic steps per actor step
  double policy_noise = 0.2;  // target smoothing noise in z-space
  double noise_clip = 0.5;
};

// The defaults were chosen in closed loop on validation days 231-233, never
// the test days (RESULTS.md, "CQL"): the first version (weight 1, 10 + 10
// plans uniform over the plan set) jammed every day.
struct CqlConfig {
  // Weight of the CQL(H) penalty; with target_gap > 0, its starting value.
  double penalty = 50.0;
  int sampled_actions = 2;  // per state, from the policy and uniform each
  double entropy = 0.2;     // fixed SAC temperature
  // > 0: CQL's Lagrangian form. The weight is learnt by dual ascent so that
  // the penalty's gap (log-mean-exp of Q over the sampled actions minus Q
  // of the dataset's) stays at or below this, in standardised reward units.
  // 0: the fixed weight `penalty`.
  double target_gap = 0.0;
  // Weigh each sampled action by the inverse of the density it was drawn
  // from (the CQL paper's importance-sampled log-sum-exp). Off by default:
  // the policy's density on plans grows without bound near the plan set's
  // corners, so the weights switch the penalty off where the actor goes.
  bool importance_sampling = false;
  // > 0: the uniform penalty plans are drawn uniform over [-b, b]^Z in the
  // policy's z (most of them near the plan set's corners, where an actor
  // that climbs the critics ends up); 0: uniform over the plan set.
  double uniform_z_box = 4.0;
  // Gradient steps at the start in which the policy is fitted by maximum
  // likelihood of the dataset's plans instead of to the critics (CQL's
  // policy_eval_start): the critics learn the data before the policy leaves it.
  long policy_warmup = 2000;
};

// The plan a trained policy executes for a state. The policy is a Gaussian
// over z and a plan is a nonlinear map of z, so "the policy's action" is a
// choice; it changes what a deterministic policy does where the data put
// mass near a bound.
enum class PlanSummary {
  kMedian,  // the z-space mean mapped to a plan (the cycle's median)
  kMean,    // the mean plan E[a(z)], z ~ N(mu, sigma)
  kMode,    // the most probable plan: the mode of the density on plans
};
const char* PlanSummaryName(PlanSummary s);
// "median", "mean", "mode"; throws OptionError(field) otherwise.
PlanSummary ParsePlanSummary(const std::string& name,
                             const std::string& field = "action");

struct OfflineLearnerConfig {
  OfflineAlgorithm algorithm = OfflineAlgorithm::kSql;
  NetworkConfig net;
  SqlConfig sql;
  IqlConfig iql;
  Td3BcConfig td3bc;
  CqlConfig cql;
  // What the deployed policy executes. Checkpoints from before the field
  // read as kMedian, which is what they executed.
  PlanSummary action = PlanSummary::kMedian;
  std::uint64_t seed = 1;
  // Days of the dataset to train on (empty: all).
  std::vector<int> train_days;
  void Validate() const;  // throws OptionError naming the field
  std::string ToJson() const;
  static OfflineLearnerConfig FromJson(const std::string& text,
                                       const std::string& source);
  // A checkpoint's config.json; throws InputError naming the file.
  static OfflineLearnerConfig FromFile(const std::string& path);
};

}  // namespace d2tsc

#endif  // D2TSC_RL_OFFLINE_LEARNER_CONFIG_H_
