// OfflineLearner: the offline RL learners of DESIGN.md §13 on one shared
// dataset, network set and training loop: Sparse Q-Learning as in the paper
// (value loss (lv), Bellman loss, policy weighted by (lpi) or by the
// official code's max(Q - V, 0); Gaussian state noise in the V and Q losses),
// and the baselines BC, IQL, TD3+BC and CQL, one file each in rl/learners/.
// The policy is a Gaussian over z = (logit of the normalised cycle, additive
// log-ratios of the green shares) pushed through the inverse maps
// (rl/plan_distribution.h), so every sample is a feasible plan (PlanAction)
// and the log-probability of a dataset action is exact.
// Every random number comes from the learner's own seeded generator, saved
// in checkpoints, so a resumed run equals an uninterrupted one. Torch stays
// behind this header (pimpl): including it costs nothing.
#ifndef D2TSC_RL_OFFLINE_LEARNER_H_
#define D2TSC_RL_OFFLINE_LEARNER_H_

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rl/offline_dataset.h"
#include "rl/offline_learner_config.h"

namespace d2tsc {

struct TrainStepLosses {
  double value = 0.0, q = 0.0, policy = 0.0;  // NaN where not used
  // CQL: the penalty's gap (log-mean-exp Q of the sampled plans minus Q of
  // the data's, mean of the two critics) and its weight; NaN otherwise.
  double cql_gap = NAN, cql_weight = NAN;
};

class OfflineLearner {
 public:
  OfflineLearner(const OfflineDataset& dataset,
                 const OfflineLearnerConfig& config);
  ~OfflineLearner();
  TrainStepLosses Step();
  long step() const;
  int train_transitions() const;
  // DIR/config.json, networks, optimisers, step and generator state.
  void Save(const std::string& dir) const;
  // Restores a Save of a learner with the same dataset and config.
  void Load(const std::string& dir);
  // The plan the policy executes (config.action's summary of its
  // distribution) for raw (unnormalised) state features.
  std::vector<double> Act(const std::vector<double>& state) const;
  // log pi(a|s) of raw states and normalised actions (exact density).
  double LogProb(const std::vector<double>& state,
                 const std::vector<double>& action) const;
  // Every parameter of every network, flattened (for tests of resume).
  std::vector<float> Parameters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The shared object whose sgemm_ serves torch's matrix products in this
// process (the BLAS that sets the training speed; "" if none is loaded).
// d2tsc train and rl_benchmark print it, so the two can be compared.
std::string BlasLibrary();

// A trained policy loaded for deployment: DIR holds a Save and
// dataset.json's statistics are in the checkpoint.
class OfflinePolicy {
 public:
  explicit OfflinePolicy(const std::string& dir);
  ~OfflinePolicy();
  std::vector<double> Act(const std::vector<double>& state) const;
  bool phase_pooling() const;
  // The dataset's state columns the policy was trained on, in order.
  const std::vector<std::string>& state_names() const;
  int action_size() const;
  const OfflineLearnerConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace d2tsc

#endif  // D2TSC_RL_OFFLINE_LEARNER_H_
