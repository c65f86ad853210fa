#include "rl/plan_distribution.h"

#include <cmath>
#include <random>
#include <vector>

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

namespace {

// K x Z standard normal points, antithetic (rows k and k + K/2 opposite),
// from a fixed seed.
torch::Tensor FixedNormalPoints(int64_t K, int64_t Z) {
  std::mt19937_64 rng(20240101);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> v(K * Z);
  for (int64_t i = 0; i < K / 2 * Z; ++i) {
    v[i] = normal(rng);
    v[i + K / 2 * Z] = -v[i];
  }
  return torch::from_blob(v.data(), {K, Z}, torch::kFloat32).clone();
}

torch::Tensor MeanPlan(const torch::Tensor& mu, const torch::Tensor& sd) {
  constexpr int64_t K = 2048;
  const int64_t B = mu.size(0), Z = mu.size(1);
  const torch::Tensor e = FixedNormalPoints(K, Z);
  // [B, K, Z] -> plans [B*K, A] -> mean over K.
  const torch::Tensor z =
      (mu.unsqueeze(1) + sd.unsqueeze(1) * e.unsqueeze(0)).reshape({B * K, Z});
  return ZToAction(z).reshape({B, K, Z + 1}).mean(1);
}

torch::Tensor ModePlan(const torch::Tensor& mu, const torch::Tensor& sd) {
  const torch::Tensor var = sd * sd;
  const int64_t P = mu.size(1);
  torch::Tensor z = mu.clone();
  for (int it = 0; it < 200; ++it) {
    const torch::Tensor a = ZToAction(z);
    // d log|det| / dz: 1 - 2c for the cycle, 1 - P y_k for share k < P.
    const torch::Tensor grad = torch::cat(
        {1 - 2 * a.narrow(1, 0, 1), 1 - P * a.narrow(1, 1, P - 1)}, 1);
    const torch::Tensor next = torch::clamp(mu - var * grad, -8.0, 8.0);
    z = 0.5 * z + 0.5 * next;  // damped: the plain map can oscillate
  }
  return ZToAction(z);
}

}  // namespace

torch::Tensor SummarisePlan(const torch::Tensor& mu,
                            const torch::Tensor& log_std, PlanSummary how) {
  switch (how) {
    case PlanSummary::kMedian:
      return ZToAction(mu);
    case PlanSummary::kMean:
      return MeanPlan(mu, log_std.exp());
    case PlanSummary::kMode:
      return ModePlan(mu, log_std.exp());
  }
  return ZToAction(mu);
}

}  // namespace d2tsc::rl
