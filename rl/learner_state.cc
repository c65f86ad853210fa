#include "rl/learner_state.h"

namespace d2tsc::rl {

namespace {

bool UsesQ(OfflineAlgorithm a) { return a != OfflineAlgorithm::kBc; }
bool UsesV(OfflineAlgorithm a) {
  return a == OfflineAlgorithm::kSql || a == OfflineAlgorithm::kIql;
}

}  // namespace

void LearnerState::BuildNetworks() {
  torch::manual_seed(cfg.seed);
  rng.seed(cfg.seed);
  const NetworkConfig& n = cfg.net;
  const torch::optim::AdamOptions adam(n.learning_rate);
  policy = Mlp(S, 2 * Z, n);
  policy_opt = std::make_unique<torch::optim::Adam>(policy->parameters(), adam);
  if (cfg.algorithm == OfflineAlgorithm::kTd3Bc) {
    policy_target = Mlp(S, 2 * Z, n);
    HardCopy(policy_target, policy);
  }
  if (UsesQ(cfg.algorithm)) {
    q1 = Mlp(S + A, 1, n);
    q2 = Mlp(S + A, 1, n);
    q1_target = Mlp(S + A, 1, n);
    q2_target = Mlp(S + A, 1, n);
    HardCopy(q1_target, q1);
    HardCopy(q2_target, q2);
    std::vector<torch::Tensor> qp = q1->parameters();
    for (const torch::Tensor& p : q2->parameters()) qp.push_back(p);
    q_opt = std::make_unique<torch::optim::Adam>(qp, adam);
  }
  if (cfg.algorithm == OfflineAlgorithm::kCql && cfg.cql.target_gap > 0) {
    cql_log_weight = torch::nn::Sequential(
        torch::nn::Linear(torch::nn::LinearOptions(1, 1).bias(false)));
    {
      torch::NoGradGuard g;
      cql_log_weight->parameters()[0].fill_(std::log(cfg.cql.penalty));
    }
    cql_weight_opt = std::make_unique<torch::optim::Adam>(
        cql_log_weight->parameters(), adam);
  }
  if (UsesV(cfg.algorithm)) {
    value = Mlp(S, 1, n);
    value_opt = std::make_unique<torch::optim::Adam>(value->parameters(), adam);
  }
}

Batch LearnerState::SampleBatch() {
  std::uniform_int_distribution<int64_t> pick(0, N - 1);
  std::vector<int64_t> idx(cfg.net.batch_size);
  for (int64_t& i : idx) i = pick(rng);
  const torch::Tensor index = torch::tensor(idx, torch::kInt64);
  return {states.index_select(0, index), actions.index_select(0, index),
          rewards.index_select(0, index), next_states.index_select(0, index)};
}

torch::Tensor LearnerState::Randn(int64_t rows, int64_t cols) {
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> v(rows * cols);
  for (float& x : v) x = normal(rng);
  return FromFloats(v, rows, cols);
}

torch::Tensor LearnerState::Uniform(int64_t rows, int64_t cols, float lo,
                                    float hi) {
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(rows * cols);
  for (float& x : v) x = u(rng);
  return FromFloats(v, rows, cols);
}

torch::Tensor LearnerState::Q(torch::nn::Sequential& q, const torch::Tensor& s,
                              const torch::Tensor& a) {
  return q->forward(torch::cat({s, a}, 1)).squeeze(1);
}

void LearnerState::UpdateQTargets() {
  SoftUpdate(q1_target, q1, cfg.net.target_update);
  SoftUpdate(q2_target, q2, cfg.net.target_update);
}

void LearnerState::Descend(torch::optim::Adam& opt, const torch::Tensor& loss) {
  opt.zero_grad();
  loss.backward();
  opt.step();
}

std::vector<std::pair<std::string, torch::nn::Sequential*>>
LearnerState::Networks() {
  std::vector<std::pair<std::string, torch::nn::Sequential*>> n = {
      {"policy", &policy}};
  if (policy_target) n.push_back({"policy_target", &policy_target});
  if (UsesQ(cfg.algorithm)) {
    n.push_back({"q1", &q1});
    n.push_back({"q2", &q2});
    n.push_back({"q1_target", &q1_target});
    n.push_back({"q2_target", &q2_target});
  }
  if (UsesV(cfg.algorithm)) n.push_back({"value", &value});
  if (cql_log_weight) n.push_back({"cql_log_weight", &cql_log_weight});
  return n;
}

std::vector<std::pair<std::string, torch::optim::Adam*>>
LearnerState::Optimisers() {
  std::vector<std::pair<std::string, torch::optim::Adam*>> o = {
      {"policy_opt", policy_opt.get()}};
  if (q_opt) o.push_back({"q_opt", q_opt.get()});
  if (value_opt) o.push_back({"value_opt", value_opt.get()});
  if (cql_weight_opt) o.push_back({"cql_weight_opt", cql_weight_opt.get()});
  return o;
}

}  // namespace d2tsc::rl
