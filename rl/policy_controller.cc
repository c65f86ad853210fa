#include "rl/policy_controller.h"

#include <fstream>

#include "estimation/io/csv_metadata.h"
#include "estimation/io/estimate_writer.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "rl/offline_learner.h"
#include "rl/plan_action.h"
#include "rl/state_features.h"

namespace d2tsc {

namespace {

class PolicyController : public SignalController {
 public:
  PolicyController(const std::string& dir, const Intersection& x,
                   const std::string& decisions_csv)
      : x_(x), policy_(dir) {
    features_.phase_pooling = policy_.phase_pooling();
    // A policy of another intersection would read misaligned columns.
    const std::vector<std::string> names = StateFeatureNames(x_, features_);
    if (names != policy_.state_names() ||
        ActionSize(x_) != policy_.action_size()) {
      size_t k = 0;
      while (k < names.size() && k < policy_.state_names().size() &&
             names[k] == policy_.state_names()[k])
        ++k;
      throw InputError(
          dir + "/normalisation.json", 0, "state_names",
          k < policy_.state_names().size() ? policy_.state_names()[k] : "",
          "the policy was trained on other state columns than this "
          "intersection gives (first difference at column " +
              std::to_string(k + 1) + ")");
    }
    name_ = std::string("policy:") +
            OfflineAlgorithmName(policy_.config().algorithm);
    if (!decisions_csv.empty()) {
      log_ = OpenOutputFile(decisions_csv);
      log_path_ = decisions_csv;
      std::string header = "decision_s";
      for (const std::string& n : StateFeatureNames(x_, features_))
        header += ",s_" + n;
      header += ",a_cycle";
      for (int p = 0; p < x_.phases_per_cycle(); ++p)
        header += ",a_green_share_" + std::to_string(p + 1);
      header += ",cycle_s";
      for (int p = 0; p < x_.phases_per_cycle(); ++p)
        header += ",green_s_" + std::to_string(p + 1);
      // The log is appended decision by decision: its notes go to the
      // sidecar now, and the CSV stays plain.
      WriteCsvMetadata(decisions_csv,
                       "# " + name_ + " from " + dir +
                           ": state s_* as the policy saw it, its action "
                           "a_*, and the plan that runs from the next cycle "
                           "start\n",
                       header);
      log_ << header << '\n';
    }
  }
  std::string name() const override { return name_; }
  TimingPlan NextPlan(const CoarseState& state) override {
    const std::vector<double> s = StateFeatures(x_, state, features_);
    const std::vector<double> a = policy_.Act(s);
    const TimingPlan p = ActionToPlan(x_, a);
    const TimingPlan plan = FeasiblePlan(
        x_, p.cycle_s, std::vector<double>(a.begin() + 1, a.end()));
    if (log_.is_open()) {
      log_ << FormatNumber(state.time_s);
      for (double v : s) log_ << ',' << FormatNumber(v);
      for (double v : a) log_ << ',' << FormatNumber(v);
      log_ << ',' << FormatNumber(plan.cycle_s);
      for (double g : plan.green_s) log_ << ',' << FormatNumber(g);
      log_ << '\n';
      CheckOutputStream(log_, log_path_);
    }
    return plan;
  }

 private:
  Intersection x_;
  OfflinePolicy policy_;
  StateFeatureOptions features_;
  std::string name_;
  std::ofstream log_;
  std::string log_path_;
};

}  // namespace

std::unique_ptr<SignalController> MakePolicyController(
    const std::string& dir, const Intersection& x,
    const std::string& decisions_csv) {
  return std::make_unique<PolicyController>(dir, x, decisions_csv);
}

}  // namespace d2tsc
