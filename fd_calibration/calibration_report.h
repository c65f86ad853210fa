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

namespace d2tsc {

void WriteFdCalibrationCsv(const std::string& path, const std::string& header,
                           const FdCalibrationResult& result);
// Reads what WriteFdCalibrationCsv wrote (lanes only; the summary is not
// stored). Throws InputError naming file, line, column and value.
std::vector<LaneFdCalibration> ReadFdCalibrationCsv(const std::string& path);

// <section id="calibration">: the table and a q(k) plot per lane with the
// prior and calibrated triangles and the median fitted saturation flow.
std::string FdCalibrationSection(const std::vector<LaneFdCalibration>& lanes);

}  // namespace d2tsc

#endif  // D2TSC_FD_CALIBRATION_CALIBRATION_REPORT_H_
