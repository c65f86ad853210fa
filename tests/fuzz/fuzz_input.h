// Helpers of the fuzz targets: the readers take file paths, so each input
// is written to a scratch file of this process first.
#ifndef D2TSC_TESTS_FUZZ_FUZZ_INPUT_H_
#define D2TSC_TESTS_FUZZ_FUZZ_INPUT_H_

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace d2tsc::fuzz {

// Writes `text` to NAME in a scratch directory of this process; returns
// its path.
inline std::string WriteScratch(const std::string& name,
                                const std::string& text) {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() /
        ("d2tsc_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
  return path;
}

}  // namespace d2tsc::fuzz

#endif  // D2TSC_TESTS_FUZZ_FUZZ_INPUT_H_
