// FdCalibration: per-lane calibration of the triangular fundamental diagram
// (jam spacing 1/k_j, starting-wave time t^S, free speed u) from the same
// coarse data the reward inference uses (DESIGN.md §11). Block coordinate
// descent on the joint misfit of FdObjective: refit every cycle's theta by
// the Ceres smoothed fit under the current FD, then fit the FD with the
// thetas held, by NLopt's DIRECT-L (global, deterministic) and BOBYQA
// (local), on parameters scaled by their defaults so that all are O(1).
// A parameter the data cannot identify keeps its default and says so: jam
// spacing and t^S need cycles whose queue reaches the end of the detection
// range; u needs free-flow samples. Uncertainty is a bootstrap over cycles,
// conditional on the fitted thetas (so it leaves out their error).
#ifndef D2TSC_FD_CALIBRATION_FD_CALIBRATION_H_
#define D2TSC_FD_CALIBRATION_FD_CALIBRATION_H_

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/ceres_fit.h"
#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/io/intersection.h"
#include "estimation/model/gp_likelihood.h"
#include "fd_calibration/fd_objective.h"

namespace d2tsc {

struct FdCalibrationOptions {
  FdObjectiveOptions objective;
  GpKernelOptions gp;       // as in the infer run
  LaneCycleFitOptions fit;  // theta bounds and min_samples
  // The per-cycle theta refit. Three starts: the calibration maximises a
  // likelihood over the fundamental diagram, so each refit wants the lowest
  // cost it can find, not the better point estimate of one start.
  CeresFitOptions ceres{.starts = 3};
  // Physical bounds of the search.
  double jam_spacing_min_m = 5.5;  // a short car bumper to bumper
  double jam_spacing_max_m = 12.0;
  double wave_speed_min_m_s = 2.5;  // starting-wave speed w = L_dr / t^S
  double wave_speed_max_m_s = 10.0;
  double free_speed_min_m_s = 5.0;
  double free_speed_max_m_s = 25.0;
  int global_evaluations = 300;  // DIRECT-L evaluations per FD fit
  int local_evaluations = 300;   // BOBYQA evaluations per FD fit
  double local_xtol_rel = 1e-6;  // BOBYQA relative tolerance on parameters
  // Alternations of theta refit and FD fit; stops early when no parameter
  // moves by more than `round_tolerance` (relative).
  int rounds = 3;
  double round_tolerance = 1e-3;
  // Jam spacing and t^S are fitted only with at least this many cycles whose
  // modelled count reaches N_cap.
  int min_cap_cycles = 10;
  // u is fitted only with at least this many free-flow samples.
  int min_free_samples = 30;
  // A fitted value within this share of its search range of a bound is "at
  // the bound": the data push it past what the search allows, so it is not
  // a calibration and the parameter keeps its prior.
  double bound_margin = 0.01;
  // A parameter whose 90% bootstrap interval spans more than this share of
  // its search range is not identifiable from the data and keeps its prior.
  double max_interval_share = 0.5;
  int bootstrap = 100;     // bootstrap resamples of the lane's cycles
  std::uint64_t seed = 1;  // seed of the bootstrap
  int threads = 0;         // worker threads over lanes (0 = all cores)
  void Validate() const;   // throws OptionError naming the field
};

// What became of one parameter. Only kIdentified is a calibration; every
// other status keeps the prior.
enum class FdParameterStatus {
  kIdentified,       // fitted inside its search range, interval narrow enough
  kTooFewData,       // not fitted: too few cycles at N_cap or free samples
  kAtBound,          // the fit ran into a search bound
  kNoGain,           // the fit did not lower the misfit of the prior FD
  kNotIdentifiable,  // the bootstrap interval spans most of the search range
};
// "identified", "too_few_data", "at_bound", "no_gain", "not_identifiable".
const char* FdParameterStatusName(FdParameterStatus status);
// The inverse; false for an unknown name.
bool ParseFdParameterStatus(const std::string& name, FdParameterStatus* status);

// The parameters in their fixed order: 0 jam spacing, 1 t^S, 2 free speed.
// Their names as the notes and the report write them.
const char* FdParameterName(int parameter);

// One calibrated parameter.
struct FdParameterEstimate {
  double prior = 0.0;  // intersection.json's value
  double value = 0.0;  // calibrated (the prior unless identified)
  // What the fit gave before a status sent the parameter back to its prior
  // (NaN when it was not fitted); for the report of a bound hit.
  double fitted = NAN;
  // Bootstrap standard deviation; the 90% interval is the bootstrap's 5-95%
  // spread re-centred on the value, [value - (q50 - q05), value + (q95 -
  // q50)], so that it contains the value even when the bootstrap median is
  // off it by boot_bias = q50 - value (all NaN unless identified).
  double sd = NAN, lo90 = NAN, hi90 = NAN, boot_bias = NAN;
  FdParameterStatus status = FdParameterStatus::kTooFewData;
  bool calibrated = false;  // status == kIdentified
};

struct LaneFdCalibration {
  std::string lane;
  double detection_range_m = 0.0;  // L_dr of the lane
  FdParameterEstimate jam_spacing_m, starting_wave_time_s, free_speed_m_s;
  FundamentalDiagram fd;        // the calibrated diagram
  double capacity_veh_s = 0.0;  // u w k_j / (u + w) of `fd`
  double prior_capacity_veh_s = 0.0;
  double median_v_s = 0.0;  // median fitted v_s over capacity cycles, veh/s
  int cycles = 0;           // cycles used
  int cap_cycles = 0;       // of which reaching N_cap (under the prior)
  int capacity_cycles = 0;  // of which in the capacity term (calibrated fit)
  int free_samples = 0;     // free-flow samples (calibrated fit)
  // Count RMSE with the thetas refit by the same Ceres fit under the prior
  // FD and under the calibrated one, veh; and the objective under each.
  double count_rmse_prior = 0.0, count_rmse = 0.0;
  double objective_prior = 0.0, objective = 0.0;
  // The same on held-out days' cycles (NaN without them; FdHoldout).
  int holdout_cycles = 0;
  double holdout_count_rmse_prior = NAN, holdout_count_rmse = NAN;
  int rounds = 0;            // alternations run
  bool converged = false;    // the last round moved no parameter
  double last_move = NAN;    // largest relative change in the last round
  int evaluations = 0;       // objective evaluations, all rounds
  std::string nlopt_result;  // NLopt result of the last local fit
  int ceres_failures = 0;    // theta refits without a usable solution
  int nlopt_failures = 0;    // NLopt runs that threw (incl. bootstrap)
  std::string note;          // why a parameter kept its default
};

struct FdCalibrationSummary {
  int lanes = 0;
  int calibrated_jam_spacing = 0, calibrated_starting_wave = 0,
      calibrated_free_speed = 0;
  int ceres_failures = 0, nlopt_failures = 0;
  double seconds = 0.0;
  std::string ToString() const;
};

struct FdCalibrationResult {
  std::vector<LaneFdCalibration> lanes;  // signalized lanes in lane order
  FdCalibrationSummary summary;
};

// `start`, when given, holds a starting theta per lane-cycle (same order as
// `cycles`; nullopt where none), for example the posterior means of an infer
// run; otherwise the first thetas come from the Ceres fit under the prior.
FdCalibrationResult CalibrateFundamentalDiagrams(
    const Intersection& intersection, const std::vector<LaneCycle>& cycles,
    const FdCalibrationOptions& options,
    const std::vector<std::optional<Theta>>* start = nullptr);

// Held-out count RMSEs within this share of each other are the same fit
// (noise in the theta refits).
constexpr double kFdHoldoutSameShare = 0.01;
// The calibrated FD fits the held-out days' counts worse than the prior by
// more than kFdHoldoutSameShare (false without held-out days).
bool FdWorseOnHoldout(const LaneFdCalibration& lane);
// At least one parameter identified.
bool FdAnyCalibrated(const LaneFdCalibration& lane);

// The before/after check on held-out days: per lane of `result`, the count
// RMSE of `holdout` (lane-cycles of other days, same intersection) with the
// thetas refit by the same Ceres fit under the prior and under the
// calibrated FD; fills the lanes' holdout_* fields. Deterministic, and the
// same for any options.threads.
void EvaluateFdOnHoldout(const Intersection& intersection,
                         const std::vector<LaneCycle>& holdout,
                         const FdCalibrationOptions& options,
                         FdCalibrationResult* result);

}  // namespace d2tsc

#endif  // D2TSC_FD_CALIBRATION_FD_CALIBRATION_H_
