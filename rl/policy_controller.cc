#include "rl/policy_controller.h"

#include "estimation/input_error.h"
#include "rl/offline_learner.h"
#include "rl/plan_action.h"
#include "rl/state_features.h"

namespace d2tsc {

namespace {

class PolicyController : public SignalController {
 public:
  PolicyController(const std::string& dir, const Intersection& x)
      : x_(x), policy_(dir) {
    features_.phase_pooling = policy_.phase_pooling();
    name_ = std::string("policy:") +
            OfflineAlgorithmName(policy_.config().algorithm);
  }
  std::string name() const override { return name_; }
  TimingPlan NextPlan(const CoarseState& state) override {
    const std::vector<double> a =
        policy_.Act(StateFeatures(x_, state, features_));
    const TimingPlan p = ActionToPlan(x_, a);
    return FeasiblePlan(x_, p.cycle_s,
                        std::vector<double>(a.begin() + 1, a.end()));
  }

 private:
  Intersection x_;
  OfflinePolicy policy_;
  StateFeatureOptions features_;
  std::string name_;
};

}  // namespace

std::unique_ptr<SignalController> MakePolicyController(const std::string& dir,
                                                       const Intersection& x) {
  return std::make_unique<PolicyController>(dir, x);
}

}  // namespace d2tsc
