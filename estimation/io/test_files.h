// Test helpers: a scratch directory and a small two-lane intersection.
#ifndef D2TSC_ESTIMATION_IO_TEST_FILES_H_
#define D2TSC_ESTIMATION_IO_TEST_FILES_H_

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace d2tsc::testing {

// A fresh directory under the system temp dir, named after the running test.
inline std::string ScratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      (std::string("d2tsc_") + info->test_suite_name() + "_" + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline std::string ReadFileText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in),
                     std::istreambuf_iterator<char>());
}

inline std::string WriteFile(const std::string& dir, const std::string& name,
                             const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// Lanes A (phase P1) and B (phase P2), one order "o" = [P1, P2], and a free
// right turn R.
inline const char* kTwoLaneJson = R"({
  "name": "two-lane",
  "lanes": [
    {"id": "A", "approach": "N", "movement": "through"},
    {"id": "B", "approach": "E", "movement": "left",
     "fd": {"jam_spacing_m": 7.5, "starting_wave_time_s": 25}},
    {"id": "R", "approach": "E", "movement": "right", "signalized": false}
  ],
  "phases": [{"id": "P1", "lanes": ["A"]}, {"id": "P2", "lanes": ["B"]}],
  "phase_orders": [{"id": "o", "phases": ["P1", "P2"]}],
  "timing_limits": {"yellow_s": 3, "all_red_s": 2}
})";

}  // namespace d2tsc::testing

#endif  // D2TSC_ESTIMATION_IO_TEST_FILES_H_
