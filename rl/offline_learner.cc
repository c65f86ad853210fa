#include "rl/offline_learner.h"

#include <dlfcn.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "rl/losses.h"

namespace d2tsc {

using nlohmann::json;

namespace {

// One thread for all of torch's math. torch::set_num_threads does not reach
// the BLAS: OpenBLAS keeps its own pool, one thread per core, whose threads
// spin against each other and any second process (2.5x slower per step on
// two vCPUs). Looked up at run time because libblas.so.3 may be another
// BLAS (the Debian alternative), which has no such call.
void UseOneMathThread() {
  torch::set_num_threads(1);
  using SetThreads = void (*)(int);
  if (auto f = reinterpret_cast<SetThreads>(
          dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    f(1);
}

}  // namespace

const char* OfflineAlgorithmName(OfflineAlgorithm a) {
  switch (a) {
    case OfflineAlgorithm::kSql:
      return "sql";
    case OfflineAlgorithm::kIql:
      return "iql";
    case OfflineAlgorithm::kTd3Bc:
      return "td3bc";
    case OfflineAlgorithm::kCql:
      return "cql";
    case OfflineAlgorithm::kBc:
      return "bc";
  }
  return "?";
}

OfflineAlgorithm ParseOfflineAlgorithm(const std::string& name) {
  for (OfflineAlgorithm a : {OfflineAlgorithm::kSql, OfflineAlgorithm::kIql,
                             OfflineAlgorithm::kTd3Bc, OfflineAlgorithm::kCql,
                             OfflineAlgorithm::kBc})
    if (name == OfflineAlgorithmName(a)) return a;
  throw OptionError("algo",
                    "must be sql, iql, td3bc, cql or bc (got '" + name + "')");
}

void OfflineLearnerConfig::Validate() const {
  if (net.hidden < 1) throw OptionError("net.hidden", "must be at least 1");
  if (net.layers < 1) throw OptionError("net.layers", "must be at least 1");
  if (!(net.learning_rate > 0))
    throw OptionError("net.learning_rate", "must be positive");
  if (net.batch_size < 1)
    throw OptionError("net.batch_size", "must be at least 1");
  if (!(net.discount >= 0 && net.discount < 1))
    throw OptionError("net.discount", "must be in [0, 1)");
  if (!(net.target_update > 0 && net.target_update <= 1))
    throw OptionError("net.target_update", "must be in (0, 1]");
  if (!(net.log_std_min < net.log_std_max))
    throw OptionError("net.log_std_min", "must be below net.log_std_max");
  if (!(sql.alpha > 0)) throw OptionError("sql.alpha", "must be positive");
  if (!(sql.noise_sd >= 0)) throw OptionError("sql.noise_sd", "must be >= 0");
  if (!(sql.noise_clip >= 0))
    throw OptionError("sql.noise_clip", "must be >= 0");
  if (!(iql.expectile > 0 && iql.expectile < 1))
    throw OptionError("iql.expectile", "must be in (0, 1)");
  if (!(iql.max_weight > 0))
    throw OptionError("iql.max_weight", "must be positive");
  if (!(td3bc.alpha > 0)) throw OptionError("td3bc.alpha", "must be positive");
  if (td3bc.policy_delay < 1)
    throw OptionError("td3bc.policy_delay", "must be at least 1");
  if (cql.sampled_actions < 1)
    throw OptionError("cql.sampled_actions", "must be at least 1");
  if (!(cql.penalty >= 0)) throw OptionError("cql.penalty", "must be >= 0");
}

std::string OfflineLearnerConfig::ToJson() const {
  const json j = {{"algorithm", OfflineAlgorithmName(algorithm)},
                  {"seed", seed},
                  {"train_days", train_days},
                  {"net",
                   {{"hidden", net.hidden},
                    {"layers", net.layers},
                    {"learning_rate", net.learning_rate},
                    {"batch_size", net.batch_size},
                    {"discount", net.discount},
                    {"target_update", net.target_update},
                    {"reward_offset", net.reward_offset},
                    {"log_std_min", net.log_std_min},
                    {"log_std_max", net.log_std_max}}},
                  {"sql",
                   {{"alpha", sql.alpha},
                    {"official_policy_weight", sql.official_policy_weight},
                    {"noise_sd", sql.noise_sd},
                    {"noise_clip", sql.noise_clip}}},
                  {"iql",
                   {{"expectile", iql.expectile},
                    {"temperature", iql.temperature},
                    {"max_weight", iql.max_weight}}},
                  {"td3bc",
                   {{"alpha", td3bc.alpha},
                    {"policy_delay", td3bc.policy_delay},
                    {"policy_noise", td3bc.policy_noise},
                    {"noise_clip", td3bc.noise_clip}}},
                  {"cql",
                   {{"penalty", cql.penalty},
                    {"sampled_actions", cql.sampled_actions},
                    {"entropy", cql.entropy}}}};
  return j.dump(2) + "\n";
}

OfflineLearnerConfig OfflineLearnerConfig::FromJson(const std::string& text,
                                                    const std::string& source) {
  OfflineLearnerConfig c;
  try {
    const json j = json::parse(text);
    c.algorithm = ParseOfflineAlgorithm(j.at("algorithm").get<std::string>());
    c.seed = j.at("seed").get<std::uint64_t>();
    c.train_days = j.at("train_days").get<std::vector<int>>();
    const json& n = j.at("net");
    c.net = {n.at("hidden"),        n.at("layers"),      n.at("learning_rate"),
             n.at("batch_size"),    n.at("discount"),    n.at("target_update"),
             n.at("reward_offset"), n.at("log_std_min"), n.at("log_std_max")};
    const json& s = j.at("sql");
    c.sql = {s.at("alpha"), s.at("official_policy_weight"), s.at("noise_sd"),
             s.at("noise_clip")};
    const json& i = j.at("iql");
    c.iql = {i.at("expectile"), i.at("temperature"), i.at("max_weight")};
    const json& t = j.at("td3bc");
    c.td3bc = {t.at("alpha"), t.at("policy_delay"), t.at("policy_noise"),
               t.at("noise_clip")};
    const json& q = j.at("cql");
    c.cql = {q.at("penalty"), q.at("sampled_actions"), q.at("entropy")};
  } catch (const json::exception& e) {
    throw InputError(source, 0, "", "", e.what());
  }
  c.Validate();
  return c;
}

OfflineLearnerConfig OfflineLearnerConfig::FromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "", "cannot open");
  std::stringstream text;
  text << in.rdbuf();
  return FromJson(text.str(), path);
}

namespace {

torch::nn::Sequential Mlp(int in, int out, const NetworkConfig& n) {
  torch::nn::Sequential s;
  int d = in;
  for (int i = 0; i < n.layers; ++i) {
    s->push_back(torch::nn::Linear(d, n.hidden));
    s->push_back(torch::nn::ReLU());
    d = n.hidden;
  }
  s->push_back(torch::nn::Linear(d, out));
  return s;
}

// a = [c, y_1..y_P] from z = [logit c, log(y_p / y_P) for p < P].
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

// log |det d(c, y_1..y_{P-1}) / dz| = log c (1 - c) + sum_p log y_p.
torch::Tensor LogDetJacobian(const torch::Tensor& a) {
  return torch::log(a.narrow(1, 0, 1) * (1 - a.narrow(1, 0, 1))).sum(1) +
         torch::log(a.narrow(1, 1, a.size(1) - 1)).sum(1);
}

torch::Tensor GaussianLogPdf(const torch::Tensor& z, const torch::Tensor& mu,
                             const torch::Tensor& log_std) {
  const torch::Tensor u = (z - mu) / log_std.exp();
  return (-0.5 * u * u - log_std - 0.5 * std::log(2 * M_PI)).sum(1);
}

torch::Tensor FromFloats(const std::vector<float>& v, int64_t rows,
                         int64_t cols) {
  return torch::from_blob(const_cast<float*>(v.data()), {rows, cols},
                          torch::kFloat32)
      .clone();
}

void SoftUpdate(torch::nn::Sequential& target, const torch::nn::Sequential& src,
                double rate) {
  torch::NoGradGuard g;
  auto tp = target->parameters();
  auto sp = src->parameters();
  for (size_t i = 0; i < tp.size(); ++i) tp[i].mul_(1 - rate).add_(sp[i], rate);
}

void HardCopy(torch::nn::Sequential& target, const torch::nn::Sequential& src) {
  SoftUpdate(target, src, 1.0);
}

struct Normaliser {
  std::vector<float> mean, sd;
  torch::Tensor Apply(const std::vector<double>& s) const {
    std::vector<float> v(s.size());
    for (size_t j = 0; j < s.size(); ++j)
      v[j] = static_cast<float>((s[j] - mean[j]) / sd[j]);
    return FromFloats(v, 1, static_cast<int64_t>(v.size()));
  }
};

// Mean and log-std in z-space of the policy network's output.
std::pair<torch::Tensor, torch::Tensor> PolicyHead(
    torch::nn::Sequential& policy, const torch::Tensor& s,
    const NetworkConfig& n) {
  const torch::Tensor out = policy->forward(s);
  const int64_t Z = out.size(1) / 2;
  return {out.narrow(1, 0, Z),
          torch::clamp(out.narrow(1, Z, Z), n.log_std_min, n.log_std_max)};
}

}  // namespace

struct OfflineLearner::Impl {
  OfflineLearnerConfig cfg;
  int S = 0, A = 0, Z = 0, N = 0;
  bool ppl = true;
  std::vector<std::string> state_names;
  Normaliser norm;
  float reward_mean = 0, reward_sd = 1;
  torch::Tensor states, actions, rewards, next_states;
  torch::nn::Sequential policy{nullptr}, policy_target{nullptr}, q1{nullptr},
      q2{nullptr}, q1_target{nullptr}, q2_target{nullptr}, value{nullptr};
  std::unique_ptr<torch::optim::Adam> policy_opt, q_opt, value_opt;
  std::mt19937_64 rng;
  long step = 0;

  bool uses_q() const { return cfg.algorithm != OfflineAlgorithm::kBc; }
  bool uses_v() const {
    return cfg.algorithm == OfflineAlgorithm::kSql ||
           cfg.algorithm == OfflineAlgorithm::kIql;
  }

  torch::Tensor Randn(int64_t rows, int64_t cols) {
    std::normal_distribution<float> normal(0.0f, 1.0f);
    std::vector<float> v(rows * cols);
    for (float& x : v) x = normal(rng);
    return FromFloats(v, rows, cols);
  }
  torch::Tensor Uniform(int64_t rows, int64_t cols, float lo, float hi) {
    std::uniform_real_distribution<float> u(lo, hi);
    std::vector<float> v(rows * cols);
    for (float& x : v) x = u(rng);
    return FromFloats(v, rows, cols);
  }
  torch::Tensor Q(torch::nn::Sequential& q, const torch::Tensor& s,
                  const torch::Tensor& a) {
    return q->forward(torch::cat({s, a}, 1)).squeeze(1);
  }
  torch::Tensor LogProb(const torch::Tensor& s, const torch::Tensor& a) {
    auto [mu, log_std] = PolicyHead(policy, s, cfg.net);
    return GaussianLogPdf(ActionToZ(a), mu, log_std) - LogDetJacobian(a);
  }

  TrainStepLosses Step() {
    const int B = cfg.net.batch_size;
    std::uniform_int_distribution<int64_t> pick(0, N - 1);
    std::vector<int64_t> idx(B);
    for (int64_t& i : idx) i = pick(rng);
    const torch::Tensor index = torch::tensor(idx, torch::kInt64);
    const torch::Tensor s = states.index_select(0, index);
    const torch::Tensor a = actions.index_select(0, index);
    const torch::Tensor r = rewards.index_select(0, index);
    const torch::Tensor s2 = next_states.index_select(0, index);
    const double gamma = cfg.net.discount;
    TrainStepLosses out{NAN, NAN, NAN};
    switch (cfg.algorithm) {
      case OfflineAlgorithm::kSql:
      case OfflineAlgorithm::kIql: {
        const bool sql = cfg.algorithm == OfflineAlgorithm::kSql;
        // The paper's augmentation: noisy states in the V and Q losses.
        torch::Tensor sn = s;
        if (sql && cfg.sql.noise_sd > 0)
          sn = s + torch::clamp(Randn(B, S) * cfg.sql.noise_sd,
                                -cfg.sql.noise_clip, cfg.sql.noise_clip);
        torch::Tensor q_t;
        {
          torch::NoGradGuard g;
          q_t = torch::min(Q(q1_target, s, a), Q(q2_target, s, a));
        }
        const torch::Tensor v = value->forward(sn).squeeze(1);
        const torch::Tensor v_loss =
            sql ? rl::SqlValueLoss(q_t - v, cfg.sql.alpha)
                : rl::ExpectileLoss(q_t - v, cfg.iql.expectile);
        value_opt->zero_grad();
        v_loss.backward();
        value_opt->step();
        torch::Tensor target, weight;
        {
          torch::NoGradGuard g;
          target = r + gamma * value->forward(s2).squeeze(1);
          const torch::Tensor adv = q_t - value->forward(s).squeeze(1);
          weight = sql ? rl::SqlPolicyWeight(adv, cfg.sql.alpha,
                                             cfg.sql.official_policy_weight)
                       : rl::AdvantageWeight(adv, cfg.iql.temperature,
                                             cfg.iql.max_weight);
        }
        const torch::Tensor q_loss = torch::mse_loss(Q(q1, sn, a), target) +
                                     torch::mse_loss(Q(q2, sn, a), target);
        q_opt->zero_grad();
        q_loss.backward();
        q_opt->step();
        const torch::Tensor p_loss = -(weight * LogProb(s, a)).mean();
        policy_opt->zero_grad();
        p_loss.backward();
        policy_opt->step();
        SoftUpdate(q1_target, q1, cfg.net.target_update);
        SoftUpdate(q2_target, q2, cfg.net.target_update);
        out = {v_loss.item<double>(), q_loss.item<double>(),
               p_loss.item<double>()};
        break;
      }
      case OfflineAlgorithm::kBc: {
        const torch::Tensor p_loss = -LogProb(s, a).mean();
        policy_opt->zero_grad();
        p_loss.backward();
        policy_opt->step();
        out.policy = p_loss.item<double>();
        break;
      }
      case OfflineAlgorithm::kTd3Bc: {
        torch::Tensor target;
        {
          torch::NoGradGuard g;
          const torch::Tensor mu2 =
              PolicyHead(policy_target, s2, cfg.net).first;
          const torch::Tensor noise =
              torch::clamp(Randn(B, Z) * cfg.td3bc.policy_noise,
                           -cfg.td3bc.noise_clip, cfg.td3bc.noise_clip);
          const torch::Tensor a2 = ZToAction(mu2 + noise);
          target = r + gamma * torch::min(Q(q1_target, s2, a2),
                                          Q(q2_target, s2, a2));
        }
        const torch::Tensor q_loss = torch::mse_loss(Q(q1, s, a), target) +
                                     torch::mse_loss(Q(q2, s, a), target);
        q_opt->zero_grad();
        q_loss.backward();
        q_opt->step();
        out.q = q_loss.item<double>();
        if ((step + 1) % cfg.td3bc.policy_delay == 0) {
          const torch::Tensor pa =
              ZToAction(PolicyHead(policy, s, cfg.net).first);
          const torch::Tensor p_loss =
              rl::Td3BcActorLoss(Q(q1, s, pa), pa, a, cfg.td3bc.alpha);
          policy_opt->zero_grad();
          p_loss.backward();
          policy_opt->step();
          out.policy = p_loss.item<double>();
          SoftUpdate(policy_target, policy, cfg.net.target_update);
          SoftUpdate(q1_target, q1, cfg.net.target_update);
          SoftUpdate(q2_target, q2, cfg.net.target_update);
        }
        break;
      }
      case OfflineAlgorithm::kCql: {
        const double ent = cfg.cql.entropy;
        const int n = cfg.cql.sampled_actions;
        auto sample = [&](const torch::Tensor& st, torch::Tensor* logp) {
          auto [mu, log_std] = PolicyHead(policy, st, cfg.net);
          const torch::Tensor z = mu + log_std.exp() * Randn(st.size(0), Z);
          const torch::Tensor act = ZToAction(z);
          *logp = GaussianLogPdf(z, mu, log_std) - LogDetJacobian(act);
          return act;
        };
        torch::Tensor target;
        {
          torch::NoGradGuard g;
          torch::Tensor logp2;
          const torch::Tensor a2 = sample(s2, &logp2);
          target = r + gamma * (torch::min(Q(q1_target, s2, a2),
                                           Q(q2_target, s2, a2)) -
                                ent * logp2);
        }
        // Penalty actions: n from the policy, n uniform over the plan set.
        torch::Tensor s_rep = s.repeat_interleave(n, 0), a_pi, a_uni;
        {
          torch::NoGradGuard g;
          torch::Tensor unused;
          a_pi = sample(s_rep, &unused);
          const torch::Tensor c = Uniform(B * n, 1, 1e-3f, 1 - 1e-3f);
          const torch::Tensor e = -torch::log(Uniform(B * n, A - 1, 1e-6f, 1));
          a_uni = torch::cat({c, e / e.sum(1, true)}, 1);
        }
        torch::Tensor q_loss = torch::zeros({});
        for (torch::nn::Sequential* q : {&q1, &q2}) {
          const torch::Tensor qd = Q(*q, s, a);
          const torch::Tensor qs =
              torch::cat({Q(*q, s_rep, a_pi).view({B, n}),
                          Q(*q, s_rep, a_uni).view({B, n})},
                         1);
          q_loss = q_loss + torch::mse_loss(qd, target) +
                   cfg.cql.penalty * rl::CqlPenalty(qs, qd);
        }
        q_opt->zero_grad();
        q_loss.backward();
        q_opt->step();
        torch::Tensor logp;
        const torch::Tensor ap = sample(s, &logp);
        const torch::Tensor p_loss =
            (ent * logp - torch::min(Q(q1, s, ap), Q(q2, s, ap))).mean();
        policy_opt->zero_grad();
        p_loss.backward();
        policy_opt->step();
        SoftUpdate(q1_target, q1, cfg.net.target_update);
        SoftUpdate(q2_target, q2, cfg.net.target_update);
        out.q = q_loss.item<double>();
        out.policy = p_loss.item<double>();
        break;
      }
    }
    ++step;
    return out;
  }

  std::vector<std::pair<std::string, torch::nn::Sequential*>> Networks() {
    std::vector<std::pair<std::string, torch::nn::Sequential*>> n = {
        {"policy", &policy}};
    if (policy_target) n.push_back({"policy_target", &policy_target});
    if (uses_q()) {
      n.push_back({"q1", &q1});
      n.push_back({"q2", &q2});
      n.push_back({"q1_target", &q1_target});
      n.push_back({"q2_target", &q2_target});
    }
    if (uses_v()) n.push_back({"value", &value});
    return n;
  }
  std::vector<std::pair<std::string, torch::optim::Adam*>> Optimisers() {
    std::vector<std::pair<std::string, torch::optim::Adam*>> o = {
        {"policy_opt", policy_opt.get()}};
    if (q_opt) o.push_back({"q_opt", q_opt.get()});
    if (value_opt) o.push_back({"value_opt", value_opt.get()});
    return o;
  }
};

OfflineLearner::OfflineLearner(const OfflineDataset& d,
                               const OfflineLearnerConfig& config)
    : impl_(std::make_unique<Impl>()) {
  config.Validate();
  UseOneMathThread();
  Impl& m = *impl_;
  m.cfg = config;
  m.S = d.state_size;
  m.A = d.action_size;
  m.Z = d.action_size - 1;
  m.ppl = d.phase_pooling;
  m.state_names = d.state_names;
  m.norm = {d.state_mean, d.state_sd};
  m.reward_mean = d.reward_mean;
  m.reward_sd = d.reward_sd;
  const std::set<int> days(config.train_days.begin(), config.train_days.end());
  std::vector<float> s, a, r, s2;
  for (int i = 0; i < d.size(); ++i) {
    if (!days.empty() && !days.count(d.day[i])) continue;
    for (int j = 0; j < m.S; ++j) {
      s.push_back((d.state[i * m.S + j] - d.state_mean[j]) / d.state_sd[j]);
      s2.push_back((d.next_state[i * m.S + j] - d.state_mean[j]) /
                   d.state_sd[j]);
    }
    for (int j = 0; j < m.A; ++j) a.push_back(d.action[i * m.A + j]);
    r.push_back(static_cast<float>((d.reward[i] - d.reward_mean) / d.reward_sd +
                                   config.net.reward_offset));
  }
  m.N = static_cast<int>(r.size());
  if (m.N == 0)
    throw OptionError("train_days", "no transition of the dataset is left");
  m.states = FromFloats(s, m.N, m.S);
  m.next_states = FromFloats(s2, m.N, m.S);
  m.actions = FromFloats(a, m.N, m.A);
  m.rewards = FromFloats(r, m.N, 1).squeeze(1);
  torch::manual_seed(config.seed);
  m.rng.seed(config.seed);
  const NetworkConfig& n = config.net;
  const double lr = n.learning_rate;
  m.policy = Mlp(m.S, 2 * m.Z, n);
  m.policy_opt = std::make_unique<torch::optim::Adam>(
      m.policy->parameters(), torch::optim::AdamOptions(lr));
  if (config.algorithm == OfflineAlgorithm::kTd3Bc) {
    m.policy_target = Mlp(m.S, 2 * m.Z, n);
    HardCopy(m.policy_target, m.policy);
  }
  if (m.uses_q()) {
    m.q1 = Mlp(m.S + m.A, 1, n);
    m.q2 = Mlp(m.S + m.A, 1, n);
    m.q1_target = Mlp(m.S + m.A, 1, n);
    m.q2_target = Mlp(m.S + m.A, 1, n);
    HardCopy(m.q1_target, m.q1);
    HardCopy(m.q2_target, m.q2);
    std::vector<torch::Tensor> qp = m.q1->parameters();
    for (const torch::Tensor& p : m.q2->parameters()) qp.push_back(p);
    m.q_opt =
        std::make_unique<torch::optim::Adam>(qp, torch::optim::AdamOptions(lr));
  }
  if (m.uses_v()) {
    m.value = Mlp(m.S, 1, n);
    m.value_opt = std::make_unique<torch::optim::Adam>(
        m.value->parameters(), torch::optim::AdamOptions(lr));
  }
}

OfflineLearner::~OfflineLearner() = default;

TrainStepLosses OfflineLearner::Step() { return impl_->Step(); }
long OfflineLearner::step() const { return impl_->step; }
int OfflineLearner::train_transitions() const { return impl_->N; }

namespace {

void WriteNormalisation(const std::string& dir, const Normaliser& norm, int S,
                        int A, bool ppl,
                        const std::vector<std::string>& state_names) {
  const json j = {{"state_names", state_names}, {"state_mean", norm.mean},
                  {"state_sd", norm.sd},        {"state_size", S},
                  {"action_size", A},           {"phase_pooling", ppl}};
  {
    OutputFile f(dir + "/normalisation.json");
    f << j.dump(2) << "\n";
    f.Commit();
  }
}

// The policy's action for one state: the Gaussian's mean, mapped to a plan.
std::vector<double> DeterministicAction(torch::nn::Sequential& policy,
                                        const Normaliser& norm,
                                        const NetworkConfig& net,
                                        const std::vector<double>& s) {
  torch::NoGradGuard g;
  const torch::Tensor a =
      ZToAction(PolicyHead(policy, norm.Apply(s), net).first);
  return std::vector<double>(a.data_ptr<float>(),
                             a.data_ptr<float>() + a.numel());
}

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "", "cannot open");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path, 0, "", "", e.what());
  }
}

}  // namespace

void OfflineLearner::Save(const std::string& dir) const {
  Impl& m = *impl_;
  std::filesystem::create_directories(dir);
  {
    OutputFile f(dir + "/config.json");
    f << m.cfg.ToJson();
    f.Commit();
  }
  WriteNormalisation(dir, m.norm, m.S, m.A, m.ppl, m.state_names);
  // Through OutputFile: a checkpoint cut by a failed write or a kill is
  // never left under its name.
  auto save = [&](const auto& value, const std::string& name) {
    OutputFile f(dir + "/" + name + ".pt");
    torch::save(value, f.stream());
    f.Commit();
  };
  for (auto& [name, net] : m.Networks()) save(*net, name);
  for (auto& [name, opt] : m.Optimisers()) save(*opt, name);
  std::ostringstream rng;
  rng << m.rng;
  const json state = {{"step", m.step}, {"rng", rng.str()}};
  {
    OutputFile f(dir + "/trainer_state.json");
    f << state.dump(2) << "\n";
    f.Commit();
  }
}

void OfflineLearner::Load(const std::string& dir) {
  Impl& m = *impl_;
  for (auto& [name, net] : m.Networks())
    torch::load(*net, dir + "/" + name + ".pt");
  for (auto& [name, opt] : m.Optimisers())
    torch::load(*opt, dir + "/" + name + ".pt");
  const json state = ReadJson(dir + "/trainer_state.json");
  m.step = state.at("step").get<long>();
  std::istringstream rng(state.at("rng").get<std::string>());
  rng >> m.rng;
}

std::vector<double> OfflineLearner::Act(const std::vector<double>& s) const {
  return DeterministicAction(impl_->policy, impl_->norm, impl_->cfg.net, s);
}

double OfflineLearner::LogProb(const std::vector<double>& s,
                               const std::vector<double>& action) const {
  torch::NoGradGuard g;
  std::vector<float> af(action.begin(), action.end());
  return impl_
      ->LogProb(impl_->norm.Apply(s),
                FromFloats(af, 1, static_cast<int64_t>(af.size())))
      .item<double>();
}

std::vector<float> OfflineLearner::Parameters() const {
  std::vector<float> out;
  for (auto& [name, net] : impl_->Networks())
    for (const torch::Tensor& p : (*net)->parameters()) {
      const torch::Tensor c = p.detach().contiguous();
      out.insert(out.end(), c.data_ptr<float>(),
                 c.data_ptr<float>() + c.numel());
    }
  return out;
}

struct OfflinePolicy::Impl {
  OfflineLearnerConfig cfg;
  Normaliser norm;
  bool ppl = true;
  std::vector<std::string> state_names;
  int action_size = 0;
  torch::nn::Sequential policy{nullptr};
};

OfflinePolicy::OfflinePolicy(const std::string& dir)
    : impl_(std::make_unique<Impl>()) {
  UseOneMathThread();
  impl_->cfg = OfflineLearnerConfig::FromFile(dir + "/config.json");
  const std::string norm_path = dir + "/normalisation.json";
  const json n = ReadJson(norm_path);
  int S = 0, A = 0;
  try {
    impl_->norm = {n.at("state_mean").get<std::vector<float>>(),
                   n.at("state_sd").get<std::vector<float>>()};
    impl_->ppl = n.at("phase_pooling").get<bool>();
    S = n.at("state_size");
    A = n.at("action_size");
    impl_->state_names = n.at("state_names").get<std::vector<std::string>>();
  } catch (const json::exception& e) {
    throw InputError(norm_path, 0, "", "", e.what());
  }
  impl_->action_size = A;
  impl_->policy = Mlp(S, 2 * (A - 1), impl_->cfg.net);
  torch::load(impl_->policy, dir + "/policy.pt");
}

OfflinePolicy::~OfflinePolicy() = default;

std::vector<double> OfflinePolicy::Act(const std::vector<double>& s) const {
  return DeterministicAction(impl_->policy, impl_->norm, impl_->cfg.net, s);
}
bool OfflinePolicy::phase_pooling() const { return impl_->ppl; }
const std::vector<std::string>& OfflinePolicy::state_names() const {
  return impl_->state_names;
}
int OfflinePolicy::action_size() const { return impl_->action_size; }
const OfflineLearnerConfig& OfflinePolicy::config() const { return impl_->cfg; }

}  // namespace d2tsc
