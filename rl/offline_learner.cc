#include "rl/offline_learner.h"

#include <dlfcn.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "rl/learner_state.h"
#include "rl/learners/learners.h"
#include "rl/networks.h"
#include "rl/plan_distribution.h"

namespace d2tsc {

using nlohmann::json;

struct OfflineLearner::Impl {
  rl::LearnerState m;
  bool ppl = true;
  std::vector<std::string> state_names;
  rl::Normaliser norm;

  TrainStepLosses Step() {
    const rl::Batch b = m.SampleBatch();
    TrainStepLosses out;
    switch (m.cfg.algorithm) {
      case OfflineAlgorithm::kSql:
        out = rl::SqlStep(m, b);
        break;
      case OfflineAlgorithm::kIql:
        out = rl::IqlStep(m, b);
        break;
      case OfflineAlgorithm::kTd3Bc:
        out = rl::Td3BcStep(m, b);
        break;
      case OfflineAlgorithm::kCql:
        out = rl::CqlStep(m, b);
        break;
      case OfflineAlgorithm::kBc:
        out = rl::BcStep(m, b);
        break;
    }
    ++m.step;
    return out;
  }
};

OfflineLearner::OfflineLearner(const OfflineDataset& d,
                               const OfflineLearnerConfig& config)
    : impl_(std::make_unique<Impl>()) {
  config.Validate();
  rl::UseOneMathThread();
  rl::LearnerState& m = impl_->m;
  m.cfg = config;
  m.S = d.state_size;
  m.A = d.action_size;
  m.Z = d.action_size - 1;
  impl_->ppl = d.phase_pooling;
  impl_->state_names = d.state_names;
  impl_->norm = {d.state_mean, d.state_sd};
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
  m.states = rl::FromFloats(s, m.N, m.S);
  m.next_states = rl::FromFloats(s2, m.N, m.S);
  m.actions = rl::FromFloats(a, m.N, m.A);
  m.rewards = rl::FromFloats(r, m.N, 1).squeeze(1);
  m.BuildNetworks();
}

OfflineLearner::~OfflineLearner() = default;

std::string BlasLibrary() {
  Dl_info info;
  void* f = dlsym(RTLD_DEFAULT, "sgemm_");
  if (!f || !dladdr(f, &info) || !info.dli_fname) return "";
  return info.dli_fname;
}

TrainStepLosses OfflineLearner::Step() { return impl_->Step(); }
long OfflineLearner::step() const { return impl_->m.step; }
int OfflineLearner::train_transitions() const { return impl_->m.N; }

namespace {

void WriteNormalisation(const std::string& dir, const rl::Normaliser& norm,
                        int S, int A, bool ppl,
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

// The plan the policy executes for one raw state, under the config's summary.
std::vector<double> DeterministicAction(torch::nn::Sequential& policy,
                                        const rl::Normaliser& norm,
                                        const OfflineLearnerConfig& cfg,
                                        const std::vector<double>& s) {
  torch::NoGradGuard g;
  auto [mu, log_std] = rl::PolicyHead(policy, norm.Apply(s), cfg.net);
  const torch::Tensor a =
      rl::SummarisePlan(mu, log_std, cfg.action).contiguous();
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
  rl::LearnerState& m = impl_->m;
  std::filesystem::create_directories(dir);
  {
    OutputFile f(dir + "/config.json");
    f << m.cfg.ToJson();
    f.Commit();
  }
  WriteNormalisation(dir, impl_->norm, m.S, m.A, impl_->ppl,
                     impl_->state_names);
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
  rl::LearnerState& m = impl_->m;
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
  return DeterministicAction(impl_->m.policy, impl_->norm, impl_->m.cfg, s);
}

double OfflineLearner::LogProb(const std::vector<double>& s,
                               const std::vector<double>& action) const {
  torch::NoGradGuard g;
  std::vector<float> af(action.begin(), action.end());
  return rl::PlanLogProb(impl_->m.policy, impl_->norm.Apply(s),
                         rl::FromFloats(af, 1, static_cast<int64_t>(af.size())),
                         impl_->m.cfg.net)
      .item<double>();
}

std::vector<float> OfflineLearner::Parameters() const {
  std::vector<float> out;
  for (auto& [name, net] : impl_->m.Networks())
    for (const torch::Tensor& p : (*net)->parameters()) {
      const torch::Tensor c = p.detach().contiguous();
      out.insert(out.end(), c.data_ptr<float>(),
                 c.data_ptr<float>() + c.numel());
    }
  return out;
}

struct OfflinePolicy::Impl {
  OfflineLearnerConfig cfg;
  rl::Normaliser norm;
  bool ppl = true;
  std::vector<std::string> state_names;
  int action_size = 0;
  torch::nn::Sequential policy{nullptr};
};

OfflinePolicy::OfflinePolicy(const std::string& dir)
    : impl_(std::make_unique<Impl>()) {
  rl::UseOneMathThread();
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
  impl_->policy = rl::Mlp(S, 2 * (A - 1), impl_->cfg.net);
  torch::load(impl_->policy, dir + "/policy.pt");
}

OfflinePolicy::~OfflinePolicy() = default;

std::vector<double> OfflinePolicy::Act(const std::vector<double>& s) const {
  return DeterministicAction(impl_->policy, impl_->norm, impl_->cfg, s);
}
bool OfflinePolicy::phase_pooling() const { return impl_->ppl; }
const std::vector<std::string>& OfflinePolicy::state_names() const {
  return impl_->state_names;
}
int OfflinePolicy::action_size() const { return impl_->action_size; }
const OfflineLearnerConfig& OfflinePolicy::config() const { return impl_->cfg; }

}  // namespace d2tsc
