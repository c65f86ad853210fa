#include "rl/plan_distribution.h"

#include <cmath>

namespace d2tsc::rl {

torch::Tensor ZToAction(const torch::Tensor& z) {
  const int64_t B = z.size(0), P = z.size(1);
  const torch::Tensor c = torch::sigmoid(z.narrow(1, 0, 1));
  const torch::Tensor logits =
      torch::cat({z.narrow(1, 1, P - 1), torch::zeros({B, 1})}, 1);
  return torch::cat({c, torch::softmax(logits, 1)}, 1);
}

torch::Tensor ActionToZ(const torch::Tensor& a) {
  const int64_t A = a.size(1);
  const torch::Tensor c = a.narrow(1, 0, 1);
  const torch::Tensor y = a.narrow(1, 1, A - 1);
  return torch::cat(
      {torch::log(c) - torch::log1p(-c),
       torch::log(y.narrow(1, 0, A - 2)) - torch::log(y.narrow(1, A - 2, 1))},
      1);
}

torch::Tensor LogDetJacobian(const torch::Tensor& a) {
  return torch::log(a.narrow(1, 0, 1) * (1 - a.narrow(1, 0, 1))).sum(1) +
         torch::log(a.narrow(1, 1, a.size(1) - 1)).sum(1);
}

torch::Tensor GaussianLogPdf(const torch::Tensor& z, const torch::Tensor& mu,
                             const torch::Tensor& log_std) {
  const torch::Tensor u = (z - mu) / log_std.exp();
  return (-0.5 * u * u - log_std - 0.5 * std::log(2 * M_PI)).sum(1);
}

std::pair<torch::Tensor, torch::Tensor> PolicyHead(
    torch::nn::Sequential& policy, const torch::Tensor& s,
    const NetworkConfig& n) {
  const torch::Tensor out = policy->forward(s);
  const int64_t Z = out.size(1) / 2;
  return {out.narrow(1, 0, Z),
          torch::clamp(out.narrow(1, Z, Z), n.log_std_min, n.log_std_max)};
}

torch::Tensor PlanLogProb(torch::nn::Sequential& policy, const torch::Tensor& s,
                          const torch::Tensor& a, const NetworkConfig& n) {
  auto [mu, log_std] = PolicyHead(policy, s, n);
  return GaussianLogPdf(ActionToZ(a), mu, log_std) - LogDetJacobian(a);
}

}  // namespace d2tsc::rl
