// CalibrationReport: the per-lane FD calibration report of `d2tsc
// calibrate`: fd_calibration.csv (one row per lane: each parameter's prior,
// value, bootstrap spread and whether it was calibrated; the fit quality
// before and after) and an HTML section with the table and one fundamental
// diagram plot per lane, for the standalone calibration.html and for
// `d2tsc report --calibration DIR`.
#ifndef D2TSC_FD_CALIBRATION_CALIBRATION_REPORT_H_
#define D2TSC_FD_CALIBRATION_CALIBRATION_REPORT_H_

#include <string>
#include <vector>

#include "fd_calibration/fd_calibration.h"
#include "fd_calibration/fd_observed_points.h"

namespace d2tsc {

void WriteFdCalibrationCsv(const std::string& path, const std::string& header,
                           const FdCalibrationResult& result);
// Reads what WriteFdCalibrationCsv wrote (lanes only; the summary is not
// stored). Throws InputError naming file, line, column and value.
std::vector<LaneFdCalibration> ReadFdCalibrationCsv(const std::string& path);

// How the alternation ended, in words ("converged in 2 rounds", or how far
// the last round still moved).
std::string FdConvergenceText(const LaneFdCalibration& lane);
// One recommendation for a lane: use the calibrated parameters, either FD
// (the same fit on held-out days), do not use them (worse on held-out
// days), or keep the defaults, with the reason (HTML).
struct FdRecommendation {
  enum Kind { kUse, kEither, kDoNotUse, kKeepDefaults } kind;
  std::string html;
};
FdRecommendation RecommendFd(const LaneFdCalibration& lane);

// <section id="fd_calibration">: the parameter table with a status, interval,
// convergence and recommendation per lane, and a q(k) plot per lane with
// the observed points, the prior and calibrated triangles and the median
// fitted saturation flow.
std::string FdCalibrationSection(const std::vector<LaneFdCalibration>& lanes,
                                 const FdObservedPoints& points);

}  // namespace d2tsc

#endif  // D2TSC_FD_CALIBRATION_CALIBRATION_REPORT_H_
