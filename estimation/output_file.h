// OpenOutputFile: a file opened for writing, or an InputError naming it, so
// that an unwritable output directory stops the run with its path.
#ifndef D2TSC_ESTIMATION_OUTPUT_FILE_H_
#define D2TSC_ESTIMATION_OUTPUT_FILE_H_

#include <fstream>
#include <string>

#include "estimation/input_error.h"

namespace d2tsc {

inline std::ofstream OpenOutputFile(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, 0, "", "", "cannot write file");
  return out;
}

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_OUTPUT_FILE_H_
