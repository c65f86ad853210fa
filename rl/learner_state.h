// LearnerState: what one offline training run holds between gradient steps
// (the standardised transitions, every network and optimiser, the seeded
// generator and the step count), and the minibatch it draws. Each learner's
// update (rl/learners/) is a function of it, so the learners share the
// networks, sampling and checkpoints and differ only in their losses.
// Includes torch: only for rl/ translation units.
#ifndef D2TSC_RL_LEARNER_STATE_H_
#define D2TSC_RL_LEARNER_STATE_H_

#include <torch/torch.h>

#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "rl/networks.h"
#include "rl/offline_learner_config.h"

namespace d2tsc::rl {

// Standardised transitions of one minibatch; r is the shifted reward.
struct Batch {
  torch::Tensor s, a, r, s2;
};

struct LearnerState {
  OfflineLearnerConfig cfg;
  int S = 0, A = 0, Z = 0, N = 0;  // state, action, z sizes; transitions
  torch::Tensor states, actions, rewards, next_states;
  // Null where the algorithm has no use for them.
  torch::nn::Sequential policy{nullptr}, policy_target{nullptr}, q1{nullptr},
      q2{nullptr}, q1_target{nullptr}, q2_target{nullptr}, value{nullptr};
  // CQL's Lagrangian form: log of the penalty weight, held as a bias-free
  // 1 -> 1 linear layer so that checkpoints keep it like any network.
  torch::nn::Sequential cql_log_weight{nullptr};
  std::unique_ptr<torch::optim::Adam> policy_opt, q_opt, value_opt,
      cql_weight_opt;
  std::mt19937_64 rng;
  long step = 0;

  // Builds the networks the algorithm uses, seeded from cfg.seed.
  void BuildNetworks();
  // B transitions drawn uniformly with replacement from rng.
  Batch SampleBatch();
  // Standard normal and uniform tensors from rng (never torch's generator,
  // so a checkpoint carries every random number's source).
  torch::Tensor Randn(int64_t rows, int64_t cols);
  torch::Tensor Uniform(int64_t rows, int64_t cols, float lo, float hi);
  torch::Tensor Q(torch::nn::Sequential& q, const torch::Tensor& s,
                  const torch::Tensor& a);
  // Polyak updates of both target Q networks.
  void UpdateQTargets();
  // One Adam step of opt on loss.
  static void Descend(torch::optim::Adam& opt, const torch::Tensor& loss);

  // The networks and optimisers a checkpoint holds, by file name.
  std::vector<std::pair<std::string, torch::nn::Sequential*>> Networks();
  std::vector<std::pair<std::string, torch::optim::Adam*>> Optimisers();
};

}  // namespace d2tsc::rl

#endif  // D2TSC_RL_LEARNER_STATE_H_
