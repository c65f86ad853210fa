// The policy's distribution over timing plans (DESIGN.md §13): the policy
// network gives the mean and log-std of a Gaussian over
// z = (logit of the normalised cycle, additive log-ratios of the green
// shares), and a = [c, y_1..y_P] = (sigmoid(z_0), softmax(z_1..z_{P-1}, 0))
// maps every z to a feasible plan (PlanAction), so the density of a dataset
// action is exact through the Jacobian. Includes torch.
#ifndef D2TSC_RL_PLAN_DISTRIBUTION_H_
#define D2TSC_RL_PLAN_DISTRIBUTION_H_

#include <torch/torch.h>

#include <utility>

#include "rl/offline_learner_config.h"

namespace d2tsc::rl {

// a = [c, y_1..y_P] from z = [logit c, log(y_p / y_P) for p < P]; rows are
// batch entries.
torch::Tensor ZToAction(const torch::Tensor& z);
torch::Tensor ActionToZ(const torch::Tensor& a);

// log |det d(c, y_1..y_{P-1}) / dz| = log c (1 - c) + sum_p log y_p.
torch::Tensor LogDetJacobian(const torch::Tensor& a);

// Sum over columns of the log-density of N(mu, exp(log_std)^2) at z.
torch::Tensor GaussianLogPdf(const torch::Tensor& z, const torch::Tensor& mu,
                             const torch::Tensor& log_std);

// Mean and clamped log-std in z-space of the policy network's output.
std::pair<torch::Tensor, torch::Tensor> PolicyHead(
    torch::nn::Sequential& policy, const torch::Tensor& s,
    const NetworkConfig& n);

// log pi(a | s) of normalised states and plan actions.
torch::Tensor PlanLogProb(torch::nn::Sequential& policy, const torch::Tensor& s,
                          const torch::Tensor& a, const NetworkConfig& n);

// The plan (rows of [c, y_1..y_P]) a policy of z-space mean mu and log-std
// log_std executes under the summary `how` (OfflineLearnerConfig::action):
//   median: a(mu);
//   mean:   E[a(z)], by a fixed set of antithetic normal points (the same at
//           every call, so the policy stays deterministic);
//   mode:   argmax of log N(z(a); mu, sigma) - log |det da/dz|, the fixed
//           point z = mu - sigma^2 d log|det| / dz iterated from mu. Where
//           the density has two modes near the bounds (the logit-normal
//           with sigma > sqrt 2) it finds the one on mu's side, the higher
//           one (z about mu + sigma^2 for the upper); |z| <= 8.
torch::Tensor SummarisePlan(const torch::Tensor& mu,
                            const torch::Tensor& log_std, PlanSummary how);

}  // namespace d2tsc::rl

#endif  // D2TSC_RL_PLAN_DISTRIBUTION_H_
