// IntervalCalibration: predictive intervals that include what the model
// gets wrong. The posterior of a lane-cycle carries only the count noise of
// the GP likelihood; on SUMO truth its 90% intervals cover about half the
// true queues and delays, because the model's own error (a queue that does
// not follow Newell's triangle, a mis-set jam spacing, unobserved arrivals
// beyond the range) is larger than the count noise. This stage adds that
// error as an explicit discrepancy term, learned offline from simulated
// days with truth and never from the day being labelled:
//
//   truth = point + s * z,   s^2 = sd^2 + floor^2 + (slope * point)^2,
//
// where point and sd are the posterior point estimate and sd, floor and
// slope are fitted by Gaussian maximum likelihood on the training days, and
// z's quantiles are the empirical quantiles of the standardised training
// residuals (truth - point) / s, so heavy tails and skew are kept (split
// conformal calibration with a fitted scale). Each training day's residuals
// are standardised by the floor and slope fitted without that day (leave
// one day out, as in cross-conformal prediction): a day the fit has not
// seen errs more than the days it was fitted on, and the quantiles then
// carry that, as the days to be labelled need. Each quantity has its own
// classes, known without truth: a lane-cycle by its estimate's flags
// (in range, beyond the range, oversaturated), a 5-min interval by whether
// any of its lane-cycles is flagged oversaturated. The interval of a 5-min
// total is calibrated on 5-min totals directly, so the correlation of the
// errors of its lane-cycles (one lane, one FD, one bias) is in it.
//
// The posterior summaries are kept as they are (the sampler's output); the
// predictive quantiles are written beside them (`*_p05` ... `*_p95`).
#ifndef D2TSC_ESTIMATION_UNCERTAINTY_INTERVAL_CALIBRATION_H_
#define D2TSC_ESTIMATION_UNCERTAINTY_INTERVAL_CALIBRATION_H_

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace d2tsc {

// Levels of the predictive quantiles: the 50/80/90/95% central intervals
// and the median.
inline constexpr std::array<double, 9> kPredictiveLevels = {
    0.025, 0.05, 0.10, 0.25, 0.50, 0.75, 0.90, 0.95, 0.975};

// The column suffix of level i: p025, p05, ... p975.
const char* PredictiveLevelName(size_t i);

struct PredictiveQuantiles {
  bool valid = false;
  std::array<double, 9> q{};      // at kPredictiveLevels
  double at(double level) const;  // one of kPredictiveLevels
};

// One quantity in one class.
struct DiscrepancyClass {
  std::string quantity;  // max_queue_m | delay_veh_s | interval_delay_veh_s
  std::string name;      // in_range | beyond_range | oversaturated
  double floor = 0.0;    // in the quantity's unit
  double slope = 0.0;    // per unit of the point estimate
  std::array<double, 9> z{};  // standardised residual quantiles
  int n = 0;                  // training rows behind it
};

struct IntervalCalibrationOptions {
  // The quantiles of a class with fewer training rows fall back to the
  // Gaussian's (a small class's empirical quantiles are noise).
  int min_rows = 200;
  // z's quantiles from each day's residuals standardised by the floor and
  // slope fitted without that day, where a class has rows of at least
  // this many days (CalibrationRow::group); fewer, or 0: the residuals
  // standardised in sample.
  int min_days_left_out = 3;
  void Validate() const;  // throws OptionError naming the field
};

class IntervalCalibration {
 public:
  // Fitted by `d2tsc validate --fit-intervals` on the training days of
  // ACCURACY.md (seed 1, days 1-6), default model.
  static IntervalCalibration Default();
  // The same days' Ceres point estimates (`infer --method ceres`): their
  // errors are not the posterior's, and Default() on them covers 69% of
  // the test days' max queues at 90% (ACCURACY.md).
  static IntervalCalibration DefaultCeres();
  // The built-in one for an estimate: Default() for the Newell model's
  // sampled estimates, DefaultCeres() for its Ceres point estimates, none
  // for the paper's model (not fitted).
  static IntervalCalibration DefaultFor(bool newell_model, bool sampled);
  // None: predictive quantiles are not written.
  static IntervalCalibration None() { return IntervalCalibration(); }
  // interval_calibration.json as WriteJson writes it; throws InputError.
  static IntervalCalibration ReadJson(const std::string& path);
  void WriteJson(const std::string& path, const std::string& provenance) const;

  bool empty() const { return classes_.empty(); }
  // Whether `quantity` has a class named `class_name`.
  bool HasClass(const std::string& quantity,
                const std::string& class_name) const;
  const std::vector<DiscrepancyClass>& classes() const { return classes_; }
  void Add(DiscrepancyClass c) { classes_.push_back(std::move(c)); }

  // The predictive quantiles of `quantity` in `class_name` for a posterior
  // point estimate and sd; clamped at `lower` (0: queues and delays are not
  // negative). Invalid when the class is unknown or the inputs not finite.
  PredictiveQuantiles Predict(const std::string& quantity,
                              const std::string& class_name, double point,
                              double sd, double lower = 0.0) const;

 private:
  // The class of `quantity` named `class_name`, or null.
  const DiscrepancyClass* Find(const std::string& quantity,
                               const std::string& class_name) const;
  std::vector<DiscrepancyClass> classes_;
};

// One training row: the posterior point and sd and the truth, and the day
// it comes from.
struct CalibrationRow {
  double point = 0.0, sd = 0.0, truth = 0.0;
  int group = 0;
};

// Fits floor and slope by Gaussian maximum likelihood (a grid in log
// space, then a local refinement) on all rows, and the standardised
// residual quantiles, each day's left out of the fit that standardises
// it (IntervalCalibrationOptions::min_days_left_out).
DiscrepancyClass FitDiscrepancyClass(const std::string& quantity,
                                     const std::string& name,
                                     const std::vector<CalibrationRow>& rows,
                                     const IntervalCalibrationOptions& options);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_UNCERTAINTY_INTERVAL_CALIBRATION_H_
