// The offline-RL losses on tensors, one function per equation, shared by the
// learners and tested against values worked by hand. Includes torch: only
// for rl/ translation units.
#ifndef D2TSC_RL_LOSSES_H_
#define D2TSC_RL_LOSSES_H_

#include <torch/torch.h>

namespace d2tsc::rl {

// SQL value loss, the paper's (lv) with x = Q(s,a) - V(s):
//   L_V(x) = 1(1 + x/2a > 0) (1 + x/2a)^2 - x/a, averaged.
inline torch::Tensor SqlValueLoss(const torch::Tensor& x, double alpha) {
  const torch::Tensor u = 1.0 + x / (2.0 * alpha);
  return (torch::where(u > 0, u * u, torch::zeros_like(u)) - x / alpha).mean();
}

// SQL policy weight: the paper's (lpi), (1 + x/2a)_+; or the official
// code's max(x, 0).
inline torch::Tensor SqlPolicyWeight(const torch::Tensor& x, double alpha,
                                     bool official) {
  return official ? torch::clamp_min(x, 0.0)
                  : torch::clamp_min(1.0 + x / (2.0 * alpha), 0.0);
}

// IQL expectile regression of u = Q - V: |tau - 1(u < 0)| u^2, averaged.
inline torch::Tensor ExpectileLoss(const torch::Tensor& u, double tau) {
  const torch::Tensor w = torch::where(u < 0, torch::full_like(u, 1.0 - tau),
                                       torch::full_like(u, tau));
  return (w * u * u).mean();
}

// IQL / AWR policy weight exp(beta x), capped.
inline torch::Tensor AdvantageWeight(const torch::Tensor& x, double beta,
                                     double max_weight) {
  return torch::clamp_max(torch::exp(beta * x), max_weight);
}

// TD3+BC actor loss: -lambda mean Q(s, pi(s)) + mean |pi(s) - a|^2 with
// lambda = alpha / mean |Q| (the mean taken without gradient).
inline torch::Tensor Td3BcActorLoss(const torch::Tensor& q,
                                    const torch::Tensor& pi_action,
                                    const torch::Tensor& data_action,
                                    double alpha) {
  const torch::Tensor lambda = alpha / q.abs().mean().detach();
  return -lambda * q.mean() + (pi_action - data_action).pow(2).sum(-1).mean();
}

// CQL(H) penalty: mean over the batch of logsumexp over sampled actions of
// Q minus Q of the dataset action. q_sampled: [batch, n], q_data: [batch].
inline torch::Tensor CqlPenalty(const torch::Tensor& q_sampled,
                                const torch::Tensor& q_data) {
  return (torch::logsumexp(q_sampled, 1) - q_data).mean();
}

}  // namespace d2tsc::rl

#endif  // D2TSC_RL_LOSSES_H_
