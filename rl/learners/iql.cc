// Implicit Q-Learning (Kostrikov et al. 2022): expectile regression of V and
// advantage-weighted regression of the policy, exp(beta (Q - V)) capped.
#include "rl/learners/in_sample_step.h"
#include "rl/learners/learners.h"
#include "rl/losses.h"

namespace d2tsc::rl {

TrainStepLosses IqlStep(LearnerState& m, const Batch& b) {
  const IqlConfig& c = m.cfg.iql;
  InSampleRule rule;
  rule.value_loss = [&](const torch::Tensor& u) {
    return ExpectileLoss(u, c.expectile);
  };
  rule.policy_weight = [&](const torch::Tensor& x) {
    return AdvantageWeight(x, c.temperature, c.max_weight);
  };
  return InSampleStep(m, b, rule);
}

}  // namespace d2tsc::rl
