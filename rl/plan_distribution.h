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

}  // namespace d2tsc::rl

#endif  // D2TSC_RL_PLAN_DISTRIBUTION_H_
