// One gradient step of each offline learner (DESIGN.md §13), on a minibatch
// of the run's state. Each learner is one file of this folder; SQL and IQL
// share the in-sample step (in_sample_step.h) and differ in their value
// loss and policy weight. Includes torch: only for rl/ translation units.
#ifndef D2TSC_RL_LEARNERS_LEARNERS_H_
#define D2TSC_RL_LEARNERS_LEARNERS_H_

#include "rl/learner_state.h"
#include "rl/offline_learner.h"

namespace d2tsc::rl {

TrainStepLosses SqlStep(LearnerState& m, const Batch& b);
TrainStepLosses IqlStep(LearnerState& m, const Batch& b);
TrainStepLosses Td3BcStep(LearnerState& m, const Batch& b);
TrainStepLosses CqlStep(LearnerState& m, const Batch& b);
TrainStepLosses BcStep(LearnerState& m, const Batch& b);

}  // namespace d2tsc::rl

#endif  // D2TSC_RL_LEARNERS_LEARNERS_H_
