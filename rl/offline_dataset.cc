#include "rl/offline_dataset.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "estimation/io/csv_reader.h"
#include "estimation/io/estimate_writer.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"

namespace d2tsc {

void OfflineDatasetOptions::Validate() const { action.Validate(); }

std::string OfflineDatasetSummary::ToString() const {
  std::ostringstream s;
  s << "decisions " << decisions << " = transitions " << kept << " + skipped "
    << decisions - kept;
  for (const auto& [why, n] : skipped) s << " (" << why << " " << n << ")";
  return s.str();
}

void OfflineDataset::ComputeStatistics() {
  const int n = size();
  state_mean.assign(state_size, 0.0f);
  state_sd.assign(state_size, 1.0f);
  for (int j = 0; j < state_size; ++j) {
    double m = 0.0, v = 0.0;
    for (int i = 0; i < n; ++i) m += state[i * state_size + j];
    m = n ? m / n : 0.0;
    for (int i = 0; i < n; ++i) {
      const double d = state[i * state_size + j] - m;
      v += d * d;
    }
    const double sd = n > 1 ? std::sqrt(v / (n - 1)) : 0.0;
    state_mean[j] = static_cast<float>(m);
    state_sd[j] = sd > 1e-6 ? static_cast<float>(sd) : 1.0f;
  }
  double m = 0.0, v = 0.0;
  for (float r : reward) m += r;
  m = n ? m / n : 0.0;
  for (float r : reward) v += (r - m) * (r - m);
  const double sd = n > 1 ? std::sqrt(v / (n - 1)) : 0.0;
  reward_mean = static_cast<float>(m);
  reward_sd = sd > 1e-6 ? static_cast<float>(sd) : 1.0f;
}

namespace {

// interval start (ms) -> the paper's flow-weighted reward mean, veh s.
std::map<long long, double> ReadRewards(const std::string& path) {
  CsvReader csv(path);
  const int start = csv.ColumnIndex("interval_start_s");
  const int mean = csv.ColumnIndex("reward_flow_weighted_mean");
  std::map<long long, double> out;
  while (csv.Next())
    out[std::llround(1000 * csv.Number(start))] = csv.NumberOrNan(mean);
  return out;
}

}  // namespace

std::map<long long, double> TruthRewards(const std::string& truth_csv,
                                         const Intersection& x) {
  CsvReader csv(truth_csv);
  const int lane = csv.ColumnIndex("lane");
  const int start = csv.ColumnIndex("cycle_start_s");
  const int red = csv.ColumnIndex("red_s");
  const int green = csv.ColumnIndex("green_s");
  const int delay = csv.ColumnIndex("delay_veh_s");
  const int served = csv.ColumnIndex("served_veh");
  const double dt = x.flow_interval_s;
  std::map<long long, std::pair<double, double>> sums;  // sum d x, sum x
  while (csv.Next()) {
    const std::optional<int> l = x.LaneIndex(csv.Text(lane));
    if (!l)
      throw InputError(truth_csv, csv.line(), "lane", csv.Text(lane),
                       "not a lane of intersection.json");
    if (!x.lanes[*l].signalized) continue;
    const double mid =
        csv.Number(start) + 0.5 * (csv.Number(red) + csv.Number(green));
    const double t = std::floor(mid / dt) * dt;
    const double n = csv.Number(served);
    auto& s = sums[std::llround(1000 * t)];
    s.first += csv.Number(delay) * n;
    s.second += n;
  }
  std::map<long long, double> out;
  for (const auto& [t, s] : sums)
    out[t] = s.second > 0 ? s.first / s.second : 0.0;
  return out;
}

void AppendDay(const Intersection& x, const DetectorLog& log,
               const std::string& rewards_csv, int day,
               const OfflineDatasetOptions& o, OfflineDataset* d,
               OfflineDatasetSummary* summary) {
  o.Validate();
  if (d->state_names.empty()) {
    d->state_names = StateFeatureNames(x, o.features);
    d->phase_pooling = o.features.phase_pooling;
    d->state_size = static_cast<int>(d->state_names.size());
    d->action_size = ActionSize(x);
    d->action_names = {"cycle"};
    for (int p = 0; p < x.phases_per_cycle(); ++p)
      d->action_names.push_back("green_share_" + std::to_string(p + 1));
  } else if (StateFeatureNames(x, o.features) != d->state_names ||
             ActionSize(x) != d->action_size) {
    // Days of another intersection (or lane set) would misalign the columns.
    throw InputError(rewards_csv, 0, "", "day " + std::to_string(day),
                     "this day's intersection has other lanes, phases or "
                     "phase orders than the first day's; one dataset holds "
                     "one intersection");
  }
  const std::map<long long, double> rewards =
      o.truth_rewards ? TruthRewards(rewards_csv, x) : ReadRewards(rewards_csv);
  d->reward_source = o.truth_rewards ? "truth" : "infer";
  const int L = static_cast<int>(x.lanes.size());
  const double dt = x.flow_interval_s;
  // Interval starts present for every lane.
  std::map<long long, std::vector<double>> flows;
  for (int l = 0; l < L; ++l)
    for (const FlowInterval& f : log.flows[l]) {
      auto& v = flows[std::llround(1000 * f.start_s)];
      v.resize(L, NAN);
      v[l] = f.flow_veh;
    }
  // The state at decision time T: interval [T - dt, T) and the order of the
  // first cycle starting at or after T; nullptr reason when unavailable.
  auto state_at = [&](double T, std::vector<double>* s, int* cycle,
                      std::string* why) {
    const auto it = flows.find(std::llround(1000 * (T - dt)));
    if (it == flows.end()) {
      *why = "no_flows";
      return false;
    }
    for (double f : it->second)
      if (!std::isfinite(f)) {
        *why = "flows_missing_a_lane";
        return false;
      }
    const auto c = std::lower_bound(
        log.cycles.begin(), log.cycles.end(), T - 1e-6,
        [](const CycleTiming& c, double t) { return c.start_s < t; });
    if (c == log.cycles.end() || c->start_s >= T + dt) {
      *why = "no_cycle_starts_in_interval";
      return false;
    }
    *cycle = static_cast<int>(c - log.cycles.begin());
    CoarseState cs;
    cs.time_s = T;
    cs.flow_veh = it->second;
    cs.mean_count_veh.assign(L, 0.0);
    cs.max_count_veh.assign(L, 0.0);
    for (int l = 0; l < L; ++l) {
      const CountSeries& cnt = log.counts[l];
      const auto lo =
          std::lower_bound(cnt.time_s.begin(), cnt.time_s.end(), T - dt + 1e-9);
      const auto hi =
          std::lower_bound(cnt.time_s.begin(), cnt.time_s.end(), T + 1e-9);
      double sum = 0.0, mx = 0.0;
      for (auto p = lo; p != hi; ++p) {
        const double v = cnt.count_veh[p - cnt.time_s.begin()];
        sum += v;
        mx = std::max(mx, v);
      }
      const long n = hi - lo;
      cs.mean_count_veh[l] = n ? sum / n : 0.0;
      cs.max_count_veh[l] = mx;
    }
    cs.phase_order = c->phase_order;
    *s = StateFeatures(x, cs, o.features);
    return true;
  };
  for (const auto& [start_ms, unused] : flows) {
    (void)unused;
    const double T = start_ms / 1000.0 + dt;  // decision at the interval's end
    ++summary->decisions;
    std::vector<double> s, s2;
    int cycle = 0, next_cycle = 0;
    std::string why;
    if (!state_at(T, &s, &cycle, &why) ||
        !state_at(T + dt, &s2, &next_cycle, &why)) {
      ++summary->skipped[why];
      continue;
    }
    const auto r = rewards.find(std::llround(1000 * T));
    if (r == rewards.end() || !std::isfinite(r->second)) {
      ++summary->skipped["no_reward"];
      continue;
    }
    const CycleTiming& ct = log.cycles[cycle];
    const std::vector<double> a =
        PlanToAction(x, ct.cycle_s, ct.green_s, o.action);
    d->day.push_back(day);
    d->decision_s.push_back(T);
    for (double v : s) d->state.push_back(static_cast<float>(v));
    for (double v : a) d->action.push_back(static_cast<float>(v));
    for (double v : s2) d->next_state.push_back(static_cast<float>(v));
    d->reward.push_back(static_cast<float>(-r->second));
    ++summary->kept;
  }
}

void WriteOfflineDataset(const std::string& dir, const std::string& header,
                         const OfflineDataset& d) {
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/transitions.csv";
  OutputFile file(path);
  std::ostream& out = file.stream();
  out << header
      << "# one row per 5-min decision: state s_*, normalised action a_* "
         "(cycle in [0,1], green shares on the simplex), reward = -(the "
         "paper's flow-weighted delay) in veh s from the estimates, next "
         "state n_*\n";
  out << "day,decision_s";
  for (const auto& n : d.state_names) out << ",s_" << n;
  for (const auto& n : d.action_names) out << ",a_" << n;
  out << ",reward";
  for (const auto& n : d.state_names) out << ",n_" << n;
  out << "\n";
  for (int i = 0; i < d.size(); ++i) {
    out << d.day[i] << ',' << FormatNumber(d.decision_s[i]);
    for (int j = 0; j < d.state_size; ++j)
      out << ',' << FormatNumber(d.state[i * d.state_size + j]);
    for (int j = 0; j < d.action_size; ++j)
      out << ',' << FormatNumber(d.action[i * d.action_size + j]);
    out << ',' << FormatNumber(d.reward[i]);
    for (int j = 0; j < d.state_size; ++j)
      out << ',' << FormatNumber(d.next_state[i * d.state_size + j]);
    out << '\n';
  }
  nlohmann::json meta = {
      {"state_names", d.state_names},     {"action_names", d.action_names},
      {"phase_pooling", d.phase_pooling}, {"state_mean", d.state_mean},
      {"state_sd", d.state_sd},           {"reward_mean", d.reward_mean},
      {"reward_sd", d.reward_sd},         {"transitions", d.size()},
      {"reward_source", d.reward_source}};
  OutputFile json_file(dir + "/dataset.json");
  json_file << meta.dump(2) << "\n";
  file.Commit();
  json_file.Commit();
}

OfflineDataset ReadOfflineDataset(const std::string& dir) {
  OfflineDataset d;
  const std::string meta_path = dir + "/dataset.json";
  std::ifstream in(meta_path);
  if (!in) throw InputError(meta_path, 0, "", "", "cannot open");
  nlohmann::json meta;
  try {
    in >> meta;
    d.state_names = meta.at("state_names").get<std::vector<std::string>>();
    d.action_names = meta.at("action_names").get<std::vector<std::string>>();
    d.phase_pooling = meta.at("phase_pooling").get<bool>();
    d.state_mean = meta.at("state_mean").get<std::vector<float>>();
    d.state_sd = meta.at("state_sd").get<std::vector<float>>();
    d.reward_mean = meta.at("reward_mean").get<float>();
    d.reward_sd = meta.at("reward_sd").get<float>();
    d.reward_source = meta.value("reward_source", "infer");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(meta_path, 0, "", "", e.what());
  }
  d.state_size = static_cast<int>(d.state_names.size());
  d.action_size = static_cast<int>(d.action_names.size());
  CsvReader csv(dir + "/transitions.csv");
  const int expected = 2 + 2 * d.state_size + d.action_size + 1;
  if (static_cast<int>(csv.header().size()) != expected)
    throw InputError(csv.path(), csv.line(), "", "",
                     "header does not match dataset.json: expected " +
                         std::to_string(expected) + " columns");
  while (csv.Next()) {
    int i = 0;
    d.day.push_back(static_cast<int>(csv.Number(i++)));
    d.decision_s.push_back(csv.Number(i++));
    for (int j = 0; j < d.state_size; ++j)
      d.state.push_back(static_cast<float>(csv.Number(i++)));
    for (int j = 0; j < d.action_size; ++j)
      d.action.push_back(static_cast<float>(csv.Number(i++)));
    d.reward.push_back(static_cast<float>(csv.Number(i++)));
    for (int j = 0; j < d.state_size; ++j)
      d.next_state.push_back(static_cast<float>(csv.Number(i++)));
  }
  return d;
}

}  // namespace d2tsc
