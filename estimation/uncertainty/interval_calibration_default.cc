// The default interval calibration: fitted by
//   d2tsc validate ... --fit-intervals FILE
// on the training days of ACCURACY.md (experiments/accuracy.sh: seed 1,
// days 1-6, balance/webster/fixed at demand 0.8-1.3), default model and
// options. Never fitted on a test day.
#include "estimation/uncertainty/interval_calibration.h"

namespace d2tsc {

IntervalCalibration IntervalCalibration::Default() {
  // quantity, class, floor, slope, z at kPredictiveLevels, training rows.
  IntervalCalibration c;
  c.Add({"delay_veh_s",
         "beyond_range",
         45.8,
         0.0180631,
         {-1.95996, -1.64485, -1.28155, -0.67449, 0, 0.67449, 1.28155, 1.64485,
          1.95996},
         110});
  c.Add({"delay_veh_s",
         "in_range",
         2.7013,
         0.159733,
         {-1.25637, -0.988831, -0.678637, -0.358372, -0.0837526, 0.546022,
          1.67165, 2.31539, 2.82051},
         94290});
  c.Add({"delay_veh_s",
         "oversaturated",
         3.08973,
         0.167644,
         {-1.331, -1.16405, -0.985282, -0.608614, -0.124988, 0.217795, 0.701318,
          1.16884, 1.75193},
         8175});
  c.Add({"interval_delay_veh_s",
         "in_range",
         37.4654,
         0.0112202,
         {-1.79724, -1.65502, -1.45946, -1.06008, -0.401522, 0.502634, 1.12138,
          1.3521, 1.55588},
         962});
  c.Add({"interval_delay_veh_s",
         "oversaturated",
         39.5246,
         0.0112202,
         {-1.7511, -1.5262, -1.29661, -0.733694, 0.00866208, 0.899796, 1.45797,
          1.80468, 2.06748},
         766});
  c.Add({"max_queue_m",
         "beyond_range",
         2.3747,
         0.0702927,
         {-1.95996, -1.64485, -1.28155, -0.67449, 0, 0.67449, 1.28155, 1.64485,
          1.95996},
         110});
  c.Add({"max_queue_m",
         "in_range",
         1.00427,
         0.118767,
         {-1.90642, -1.6487, -1.34345, -0.885619, -0.437776, 0.392065, 1.02239,
          1.4184, 1.78847},
         94290});
  c.Add({"max_queue_m",
         "oversaturated",
         2.95206,
         0.141453,
         {-1.49953, -1.30007, -1.06139, -0.664688, -0.226378, 0.24834, 0.801265,
          1.29637, 1.89572},
         7457});
  return c;
}

}  // namespace d2tsc
