// The in-sample step SQL and IQL share: V is fitted to the target Q of the
// dataset's own actions under the learner's value loss, Q to the Bellman
// target r + gamma V(s'), and the policy by regression onto the dataset
// action weighted by a function of the advantage Q - V. No action outside
// the dataset is ever evaluated, which is what makes both in-sample.
#ifndef D2TSC_RL_LEARNERS_IN_SAMPLE_STEP_H_
#define D2TSC_RL_LEARNERS_IN_SAMPLE_STEP_H_

#include <functional>

#include "rl/learner_state.h"
#include "rl/offline_learner.h"

namespace d2tsc::rl {

struct InSampleRule {
  // Loss of V given x = Q_target(s, a) - V(s), averaged over the batch.
  std::function<torch::Tensor(const torch::Tensor&)> value_loss;
  // Per-transition weight of log pi(a|s) given the advantage.
  std::function<torch::Tensor(const torch::Tensor&)> policy_weight;
  // Gaussian noise on the states of the V and Q losses (0: none), clipped.
  double noise_sd = 0.0, noise_clip = 0.0;
};

TrainStepLosses InSampleStep(LearnerState& m, const Batch& b,
                             const InSampleRule& rule);

}  // namespace d2tsc::rl

#endif  // D2TSC_RL_LEARNERS_IN_SAMPLE_STEP_H_
