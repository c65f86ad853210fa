// PolicyController: a trained offline-RL policy as a SignalController for
// the SUMO closed loop: the coarse state goes through the same
// StateFeatures as the dataset, the policy's deterministic action through
// PlanAction and FeasiblePlan (whole seconds, minimum greens, cycle bounds).
#ifndef D2TSC_RL_POLICY_CONTROLLER_H_
#define D2TSC_RL_POLICY_CONTROLLER_H_

#include <memory>
#include <string>

#include "estimation/intersection.h"
#include "sumo/signal_controller.h"

namespace d2tsc {

// `policy_dir`: a checkpoint directory of `d2tsc train`. Throws InputError
// when it cannot be read or does not fit the intersection.
std::unique_ptr<SignalController> MakePolicyController(
    const std::string& policy_dir, const Intersection& intersection);

}  // namespace d2tsc

#endif  // D2TSC_RL_POLICY_CONTROLLER_H_
