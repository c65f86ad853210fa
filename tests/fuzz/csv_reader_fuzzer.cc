// Fuzz target: CsvReader over arbitrary bytes. Every input either reads or
// stops with an InputError; anything else (a crash, another exception, a
// sanitizer report) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "estimation/io/csv_reader.h"
#include "estimation/io/input_error.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  const std::string path = d2tsc::fuzz::WriteScratch(
      "in.csv", std::string(reinterpret_cast<const char*>(data), size));
  try {
    d2tsc::CsvReader csv(path);
    (void)csv.HasColumn("lane");
    while (csv.Next()) {
      for (size_t i = 0; i < csv.header().size(); ++i) {
        (void)csv.Text(static_cast<int>(i));
        try {
          (void)csv.NumberOrNan(static_cast<int>(i));
        } catch (const d2tsc::InputError&) {
        }
      }
    }
  } catch (const d2tsc::InputError&) {
  }
  return 0;
}
