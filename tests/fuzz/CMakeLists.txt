# Fuzz targets of the readers and the lane-cycle builder (issue 13). With
# clang and -DD2TSC_FUZZ=ON libFuzzer drives them (experiments/fuzz.sh, the
# recorded long runs); otherwise fuzz_driver.cc does, and CTest runs each on
# its seed corpus and a bounded number of mutations (under the sanitizers
# in a -DD2TSC_SANITIZE=ON build).
set(D2TSC_FUZZ_RUNS 20000 CACHE STRING "mutations per fuzz target in CTest")
foreach(t csv_reader intersection detector_log)
  if(D2TSC_FUZZ)
    add_executable(${t}_fuzzer ${t}_fuzzer.cc)
    target_link_options(${t}_fuzzer PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${t}_fuzzer ${t}_fuzzer.cc fuzz_driver.cc)
    add_test(NAME fuzz_${t}
             COMMAND ${t}_fuzzer -runs=${D2TSC_FUZZ_RUNS}
                     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    set_tests_properties(fuzz_${t} PROPERTIES LABELS fuzz)
  endif()
  target_link_libraries(${t}_fuzzer PRIVATE d2tsc_estimation)
endforeach()
