// Fuzz target: intersection.json over arbitrary bytes. Every input either
// parses into a checked intersection or stops with an InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "estimation/io/input_error.h"
#include "estimation/io/intersection.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  try {
    const d2tsc::Intersection x = d2tsc::ParseIntersection(
        std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
    // A parsed intersection serialises and parses back.
    (void)d2tsc::ParseIntersection(d2tsc::IntersectionToJson(x), "round");
  } catch (const d2tsc::InputError&) {
  }
  return 0;
}
