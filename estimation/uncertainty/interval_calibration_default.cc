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
         45.5933,
         0.0107982,
         {-1.95996, -1.64485, -1.28155, -0.67449, 0, 0.67449, 1.28155, 1.64485,
          1.95996},
         103});
  c.Add({"delay_veh_s",
         "in_range",
         1.90739,
         0.157366,
         {-1.49367, -1.23688, -0.972055, -0.79205, -0.389058, 0.317901, 1.32961,
          1.93221, 2.44159},
         94120});
  c.Add({"delay_veh_s",
         "oversaturated",
         6.36884,
         0.140055,
         {-1.58276, -1.39921, -1.18601, -0.750087, -0.174703, 0.216843,
          0.683582, 1.14761, 1.68179},
         8352});
  c.Add({"interval_delay_veh_s",
         "in_range",
         137.533,
         0.000429885,
         {-1.5778, -1.52634, -1.46413, -1.3214, -0.715608, -0.374903, 0.0967049,
          0.406279, 0.773585},
         945});
  c.Add({"interval_delay_veh_s",
         "oversaturated",
         164.349,
         0.00749894,
         {-1.83994, -1.59393, -1.35942, -1.14204, -0.728447, 0.411081, 1.1095,
          1.87358, 2.64365},
         783});
  c.Add({"max_queue_m",
         "beyond_range",
         2.4341,
         0.0702927,
         {-1.95996, -1.64485, -1.28155, -0.67449, 0, 0.67449, 1.28155, 1.64485,
          1.95996},
         103});
  c.Add({"max_queue_m",
         "in_range",
         1.544,
         0.113162,
         {-1.91918, -1.68324, -1.38989, -0.990956, -0.541171, 0.220985,
          0.782242, 1.12559, 1.47638},
         94120});
  c.Add({"max_queue_m",
         "oversaturated",
         3.85855,
         0.133446,
         {-1.54757, -1.32756, -1.08594, -0.69392, -0.242891, 0.235783, 0.772613,
          1.27305, 1.85571},
         7634});
  return c;
}

}  // namespace d2tsc
