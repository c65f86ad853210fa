#include "rl/offline_learner_config.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "estimation/io/input_error.h"

namespace d2tsc {

using nlohmann::json;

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

const char* PlanSummaryName(PlanSummary s) {
  switch (s) {
    case PlanSummary::kMedian:
      return "median";
    case PlanSummary::kMean:
      return "mean";
    case PlanSummary::kMode:
      return "mode";
  }
  return "?";
}

PlanSummary ParsePlanSummary(const std::string& name,
                             const std::string& field) {
  for (PlanSummary s :
       {PlanSummary::kMedian, PlanSummary::kMean, PlanSummary::kMode})
    if (name == PlanSummaryName(s)) return s;
  throw OptionError(field, "must be median, mean or mode (got '" + name + "')");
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
  if (!(cql.target_gap >= 0))
    throw OptionError("cql.target_gap", "must be >= 0");
  if (cql.target_gap > 0 && !(cql.penalty > 0))
    throw OptionError("cql.penalty",
                      "must be positive: the Lagrangian weight starts there");
  if (!(cql.uniform_z_box >= 0) || !std::isfinite(cql.uniform_z_box))
    throw OptionError("cql.uniform_z_box", "must be finite and >= 0");
  if (cql.policy_warmup < 0)
    throw OptionError("cql.policy_warmup", "must be >= 0");
}

std::string OfflineLearnerConfig::ToJson() const {
  const json j = {{"algorithm", OfflineAlgorithmName(algorithm)},
                  {"action", PlanSummaryName(action)},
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
                    {"entropy", cql.entropy},
                    {"target_gap", cql.target_gap},
                    {"importance_sampling", cql.importance_sampling},
                    {"policy_warmup", cql.policy_warmup},
                    {"uniform_z_box", cql.uniform_z_box}}}};
  return j.dump(2) + "\n";
}

OfflineLearnerConfig OfflineLearnerConfig::FromJson(const std::string& text,
                                                    const std::string& source) {
  OfflineLearnerConfig c;
  try {
    const json j = json::parse(text);
    c.algorithm = ParseOfflineAlgorithm(j.at("algorithm").get<std::string>());
    c.action = ParsePlanSummary(j.value("action", "median"));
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
    // Checkpoints from before the Lagrangian, importance sampling and the
    // warm-up read as what they ran.
    c.cql.penalty = q.at("penalty");
    c.cql.sampled_actions = q.at("sampled_actions");
    c.cql.entropy = q.at("entropy");
    c.cql.target_gap = q.value("target_gap", 0.0);
    c.cql.importance_sampling = q.value("importance_sampling", false);
    c.cql.uniform_z_box = q.value("uniform_z_box", 0.0);
    c.cql.policy_warmup = q.value("policy_warmup", 0L);
  } catch (const json::exception& e) {
    throw InputError(source, 0, "", "", e.what());
  } catch (const OptionError& e) {
    throw InputError(source, 0, e.field(), "", e.what());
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

}  // namespace d2tsc
