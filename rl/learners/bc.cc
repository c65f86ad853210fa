// Behaviour cloning: maximum likelihood of the dataset's actions.
#include "rl/learners/learners.h"
#include "rl/plan_distribution.h"

namespace d2tsc::rl {

TrainStepLosses BcStep(LearnerState& m, const Batch& b) {
  const torch::Tensor p_loss =
      -PlanLogProb(m.policy, b.s, b.a, m.cfg.net).mean();
  LearnerState::Descend(*m.policy_opt, p_loss);
  return {NAN, NAN, p_loss.item<double>()};
}

}  // namespace d2tsc::rl
