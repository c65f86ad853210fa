// fd_lanes.json: the calibrated fundamental diagram of each lane, written by
// `d2tsc calibrate` and read by `d2tsc infer --fd`. Schema:
//   {"lanes": [{"id": "N_L", "jam_spacing_m": 7.5,
//               "starting_wave_time_s": 25, "free_speed_m_s": 13.9,
//               "calibrated": ["jam_spacing_m", ...]}, ...]}
// Lanes not listed keep intersection.json's values.
#ifndef D2TSC_FD_CALIBRATION_FD_LANES_FILE_H_
#define D2TSC_FD_CALIBRATION_FD_LANES_FILE_H_

#include <string>

#include "estimation/io/intersection.h"
#include "fd_calibration/fd_calibration.h"

namespace d2tsc {

// One entry per lane with an identified parameter that is not worse on
// held-out days (the others keep intersection.json's FD); `provenance` is
// recorded as the "provenance" string of the file.
void WriteFdLanesJson(const std::string& path, const std::string& provenance,
                      const FdCalibrationResult& result);

// Overrides the FD of each listed lane of `intersection`. Returns the number
// of lanes overridden. Throws InputError naming the file, the JSON pointer
// and the value of a bad field (unknown lane, non-positive parameter).
int ApplyFdLanesJson(const std::string& path, Intersection* intersection);

}  // namespace d2tsc

#endif  // D2TSC_FD_CALIBRATION_FD_LANES_FILE_H_
