// Validation: joins lane-cycle estimates with ground truth (from the SUMO
// closed loop) and measures their errors overall, per lane and per traffic
// regime, next to a naive estimator that takes the observed counts as the
// queue. Used by `d2tsc validate` and by the audit report.
#ifndef D2TSC_ESTIMATION_VALIDATION_VALIDATION_H_
#define D2TSC_ESTIMATION_VALIDATION_VALIDATION_H_

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "estimation/uncertainty/interval_calibration.h"

namespace d2tsc {

// Which posterior summary is the point estimate. kMedianQueueMeanDelay:
// the median for the max queue (robust where the posterior piles up at the
// storage cap) and the mean for delay (additive: the expected total delay of
// an interval is the sum of the lane-cycles' means).
enum class PointEstimate { kMean, kMedian, kMedianQueueMeanDelay };

struct ValidationOptions {
  // The estimate compared with the truth.
  PointEstimate point = PointEstimate::kMedianQueueMeanDelay;
  // MAPE of max queue only over lane-cycles whose true queue is at least
  // this long, m (shorter queues make percentages meaningless).
  double mape_min_queue_m = 20.0;
  // MAPE of lane-cycle delay only where the true delay is at least this,
  // veh s (one vehicle-minute).
  double mape_min_delay_veh_s = 60.0;
  // MAPE of the 5-min total delay only over intervals whose true total is
  // at least this, veh s (an empty night interval has almost none).
  double mape_min_interval_delay_veh_s = 1.0;
  // The truth column taken as the true max queue: max_queue_m (the
  // contiguous queue) or max_halted_m (the old farthest-halted-vehicle
  // definition, to see what the definition changes).
  std::string truth_queue = "max_queue_m";
  void Validate() const;  // throws OptionError naming the field
};

// One estimate joined with its truth.
struct JoinedLaneCycle {
  int day = 0;        // index of the estimates/truth pair
  std::string label;  // the pair's label (empty when not given)
  std::string lane;
  double start_s = 0.0, red_s = 0.0, green_s = 0.0, interval_start_s = 0.0;
  double cycle_flow_veh = 0.0;
  // undersaturated | beyond_range | oversaturated | lane_end (the queue
  // reached the lane's upstream end: its true length is a lower bound)
  std::string regime;
  // The regime under the other queue definition of the truth file (empty
  // when it has only one).
  std::string other_regime;
  std::string flags;
  double true_queue_m = 0.0, true_delay_veh_s = 0.0;
  // Model: mean and 5/25/75/95% bounds.
  double queue_m = 0.0, queue_q05 = 0.0, queue_q25 = 0.0, queue_q75 = 0.0,
         queue_q95 = 0.0;
  double delay = 0.0, delay_q05 = 0.0, delay_q25 = 0.0, delay_q75 = 0.0,
         delay_q95 = 0.0;
  double queue_sd = 0.0, delay_sd = 0.0;  // posterior sds
  // Predictive quantiles with the model's error (invalid when the
  // estimates have none).
  PredictiveQuantiles queue_predictive, delay_predictive;
  // Posterior means of theta; `residual_model`: the estimates are the
  // Newell model's (theta = v_n, v_s, r_0) rather than the paper's.
  double v_n = 0.0, v_s = 0.0, third = 0.0;
  bool residual_model = false;
  // Naive: max count x jam spacing; the counts' area (sum count x 5 s).
  double naive_queue_m = 0.0, naive_delay_veh_s = 0.0;
};

struct JoinedInterval {
  int day = 0;
  std::string label;
  double start_s = 0.0;
  double true_delay_veh_s = 0.0, naive_delay_veh_s = 0.0;
  double delay = 0.0, delay_q05 = 0.0, delay_q25 = 0.0, delay_q75 = 0.0,
         delay_q95 = 0.0;
  double delay_sd = 0.0;
  PredictiveQuantiles delay_predictive;
  bool any_oversaturated = false;  // a lane-cycle flagged oversaturated
  // A lane-cycle whose true queue did not clear (regime oversaturated or
  // lane_end): the interval's regime is then "jammed", else "cleared".
  bool truth_jammed = false;
};

struct ErrorMetrics {
  int n = 0;
  double mae = 0.0, bias = 0.0, r2 = 0.0;
  int mape_n = 0;  // rows above the MAPE threshold
  double mape = 0.0;
  // Shares of truths inside the central 50/80/90/95% intervals: the
  // predictive ones where the estimates have them, else the posterior's
  // (which has no 80/95%). NaN for the naive estimator.
  double cover50 = 0.0, cover80 = 0.0, cover90 = 0.0, cover95 = 0.0;
  // The posterior's own 50/90% coverage, to see what calibration adds.
  double posterior_cover50 = 0.0, posterior_cover90 = 0.0;
  // Standard errors of cover50 and cover90 with the rows in correlated
  // clusters (ClusteredShare: a lane's cycles on a day; an hour of a day's
  // 5-min intervals), and the number of clusters; NaN with fewer than two
  // clusters or no intervals.
  double cover50_se = NAN, cover90_se = NAN;
  int clusters = 0;
  // Probability integral transform histogram: the share of truths in each
  // tenth of the predictive distribution (interpolated between its
  // quantiles); a calibrated one is flat at 0.1. Empty without predictive
  // quantiles.
  std::vector<double> pit;
};

struct MetricRow {
  std::string scope;  // overall | lane | regime | label
  // all, a lane id, a regime, or "label" / "label:regime"
  std::string group;
  std::string quantity;   // max_queue_m | delay_veh_s | interval_delay_veh_s
  std::string estimator;  // model | naive
  ErrorMetrics m;
};

struct ValidationResult {
  std::vector<JoinedLaneCycle> lane_cycles;
  std::vector<JoinedInterval> intervals;
  std::vector<MetricRow> metrics;  // empty without truth
  bool has_truth = true;
  int estimates_fitted = 0;     // ok lane-cycles in the estimates
  int estimates_unmatched = 0;  // of which without a truth row
  double share_rhat_flagged = 0.0, share_ess_flagged = 0.0;
  // Lane-cycles whose regime differs under the other queue definition, as
  // "regime -> other regime" with counts (empty when the truth has one).
  std::vector<std::pair<std::string, int>> regime_changes;
};

// Max-queue metrics leave out lane_end lane-cycles except in their own
// regime row (their truth is a lower bound); delay metrics keep them.
// estimates_dir: lane_cycles.csv and rewards.csv of `d2tsc infer`;
// truth_dir: truth_lane_cycles.csv, counts.csv and intersection.json of
// `d2tsc simulate`. Throws InputError on malformed files.
ValidationResult ValidateEstimates(const std::string& estimates_dir,
                                   const std::string& truth_dir,
                                   const ValidationOptions& options);

// Several days pooled: one estimates/truth pair per day.
struct ValidationRun {
  std::string estimates_dir;
  std::string truth_dir;
  // Groups pairs in the metrics (for example the controller and demand
  // scale of the day); empty for none.
  std::string label;
  // False for field data: truth_dir then holds only intersection.json and
  // counts.csv (the infer inputs), every truth is NaN, the regime is the
  // estimate's own class (in_range, beyond_range, oversaturated) and no
  // metric is computed.
  bool has_truth = true;
};
ValidationResult ValidateEstimates(const std::vector<ValidationRun>& runs,
                                   const ValidationOptions& options);

// metrics.csv, one row per MetricRow.
void WriteMetricsCsv(const std::string& path, const std::string& header,
                     const ValidationResult& result);
// A fixed-width table of the headline metrics for the terminal.
std::string MetricsTable(const ValidationResult& result);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_VALIDATION_VALIDATION_H_
