// SyntheticData: a model-generated intersection day for checking the
// estimator where its model is true. Every lane-cycle's counts are drawn
// from the model itself (the paper's xi_t(theta) or the Newell model's,
// plus GP noise, rounded to whole vehicles and clipped to the range), with
// theta from a time-of-day demand profile and the residual queue carried
// from cycle to cycle; flows are the model's departures per interval. The
// truth written beside the data is the model's own theta, queue and delay.
#ifndef D2TSC_ESTIMATION_VALIDATION_SYNTHETIC_DATA_H_
#define D2TSC_ESTIMATION_VALIDATION_SYNTHETIC_DATA_H_

#include <cstdint>
#include <string>

#include "estimation/io/intersection.h"
#include "estimation/model/gp_likelihood.h"

namespace d2tsc {

// A 4-arm intersection with 17 entrance lanes like the paper's site:
// dedicated left-turn lanes, through lanes and shared through-right kerb
// lanes, one free right turn; four phases (NS through, NS left, EW through,
// EW left) and two phase orders (left turns lagging, left turns leading).
Intersection FourArmIntersection();

struct SyntheticDayOptions {
  double start_s = 0.0;       // first second of the data
  double hours = 24.0;        // length of the data
  std::uint64_t seed = 1;     // all randomness flows from it
  double demand_scale = 1.0;  // multiplies every lane's arrival rate
  GpKernelOptions noise;      // GP noise added to the model counts
  // Draw the day from the Newell model (model/newell_model.h: moving
  // vehicles in the counts, residual queues carried as r_0) instead of the
  // paper's model.
  bool newell = false;
  double halt_time_s = 3.0;  // Newell: the truth's halt time
  // Each cycle's arrivals a Poisson count N around its rate (v_n = N / T_c),
  // as the estimator's prior has them (a real lane's arrivals are counts),
  // instead of a rate with a 15% spread alone.
  bool poisson_arrivals = false;
  void Validate() const;  // throws OptionError naming the field
};

struct SyntheticDaySummary {
  int cycles = 0;
  int lane_cycles = 0;
  int count_rows = 0;
  int flow_rows = 0;
};

// Writes intersection.json, counts.csv, flows.csv, timing.csv and
// truth_lane_cycles.csv into `dir` (created if missing).
SyntheticDaySummary WriteSyntheticDay(const Intersection& intersection,
                                      const SyntheticDayOptions& options,
                                      const std::string& dir);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_VALIDATION_SYNTHETIC_DATA_H_
