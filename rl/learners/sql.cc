// Sparse Q-Learning (Xu et al. 2023), the paper's learner: the value loss
// (lv), the policy weight (lpi) or the official code's max(Q - V, 0), and
// Gaussian state noise in the V and Q losses.
#include "rl/learners/in_sample_step.h"
#include "rl/learners/learners.h"
#include "rl/losses.h"

namespace d2tsc::rl {

TrainStepLosses SqlStep(LearnerState& m, const Batch& b) {
  const SqlConfig& c = m.cfg.sql;
  InSampleRule rule;
  rule.value_loss = [&](const torch::Tensor& x) {
    return SqlValueLoss(x, c.alpha);
  };
  rule.policy_weight = [&](const torch::Tensor& x) {
    return SqlPolicyWeight(x, c.alpha, c.official_policy_weight);
  };
  rule.noise_sd = c.noise_sd;
  rule.noise_clip = c.noise_clip;
  return InSampleStep(m, b, rule);
}

}  // namespace d2tsc::rl
