// OfflineDataset: transitions (s, a, r, s') per 5-min decision built from
// one or more days of coarse detector data and the rewards `d2tsc infer`
// inferred for them (DESIGN.md §13). Decision k at time T_k (the end of
// flow interval k-1): s = StateFeatures of interval k-1 with the phase order
// of the first cycle starting at or after T_k; a = that cycle's plan
// (PlanAction); r = minus the paper's flow-weighted delay reward of interval
// k, the interval the plan governs; s' = the state at T_{k+1}. Rewards come
// from the estimates, never from ground truth, except in the control that
// measures what estimation errors cost (OfflineDatasetOptions::
// truth_rewards, recorded in dataset.json). Each row keeps its day,
// so that evaluation days can be held out; the normalisation statistics of
// the dataset's own rows are stored with it.
#ifndef D2TSC_RL_OFFLINE_DATASET_H_
#define D2TSC_RL_OFFLINE_DATASET_H_

#include <map>
#include <string>
#include <vector>

#include "estimation/io/detector_log.h"
#include "estimation/io/intersection.h"
#include "rl/plan_action.h"
#include "rl/state_features.h"

namespace d2tsc {

struct OfflineDatasetOptions {
  StateFeatureOptions features;
  PlanActionOptions action;
  // The control: rewards from a simulated day's truth_lane_cycles.csv (the
  // same r_t from the true delays and served vehicles) instead of infer's.
  bool truth_rewards = false;
  void Validate() const;
};

struct OfflineDataset {
  std::vector<std::string> state_names, action_names;
  bool phase_pooling = true;
  int state_size = 0, action_size = 0;
  // Row-major, one row per transition.
  std::vector<int> day;
  std::vector<double> decision_s;  // T_k, s since the day's start
  std::vector<float> state, action, next_state;
  std::vector<float> reward;  // -delay, veh s (the paper's r_t, negated)
  // Per state feature mean and sd over the rows (sd 1 where constant), and
  // of the reward.
  std::vector<float> state_mean, state_sd;
  float reward_mean = 0.0f, reward_sd = 1.0f;
  // "infer" (the estimates) or "truth" (the control).
  std::string reward_source = "infer";
  int size() const { return static_cast<int>(reward.size()); }
  void ComputeStatistics();
};

struct OfflineDatasetSummary {
  int decisions = 0;  // candidate decisions seen
  int kept = 0;       // transitions written
  // Why the others were set aside, with counts (reason -> count).
  std::map<std::string, int> skipped;
  std::string ToString() const;
};

// Appends the transitions of one day to `dataset` (whose names and sizes are
// set on the first call). `rewards_csv` is the rewards.csv of infer, or with
// options.truth_rewards the day's truth_lane_cycles.csv. Throws
// InputError when the day's intersection does not give the same state and
// action columns as the first day's.
void AppendDay(const Intersection& intersection, const DetectorLog& log,
               const std::string& rewards_csv, int day,
               const OfflineDatasetOptions& options, OfflineDataset* dataset,
               OfflineDatasetSummary* summary);

// The paper's r_t (DESIGN.md §10) from ground truth: per interval start
// (ms), sum d x / sum x over the signalized lanes' lane-cycles whose
// midpoint falls in the interval, d the true delay and x the vehicles
// served. Throws InputError naming file, line, column and value.
std::map<long long, double> TruthRewards(const std::string& truth_csv,
                                         const Intersection& intersection);

// DIR/transitions.csv and DIR/dataset.json (names, sizes, statistics).
void WriteOfflineDataset(const std::string& dir, const std::string& header,
                         const OfflineDataset& dataset);
// Throws InputError naming file, line, column and value.
OfflineDataset ReadOfflineDataset(const std::string& dir);

}  // namespace d2tsc

#endif  // D2TSC_RL_OFFLINE_DATASET_H_
