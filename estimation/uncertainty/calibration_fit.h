// CalibrationFit: fits an IntervalCalibration from estimates joined with
// truth (`d2tsc validate --fit-intervals`): one discrepancy class per
// quantity and error class, from the training days only. Max-queue rows
// whose truth is censored (lane_end) are left out; the point estimates are
// those the predictive intervals centre on (median queue, mean delay), so
// validate must run with --point auto.
#ifndef D2TSC_ESTIMATION_UNCERTAINTY_CALIBRATION_FIT_H_
#define D2TSC_ESTIMATION_UNCERTAINTY_CALIBRATION_FIT_H_

#include "estimation/uncertainty/interval_calibration.h"
#include "estimation/validation/validation.h"

namespace d2tsc {

IntervalCalibration FitIntervalCalibration(
    const ValidationResult& joined, const IntervalCalibrationOptions& options);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_UNCERTAINTY_CALIBRATION_FIT_H_
