# End-to-end tests of the d2tsc tool: each runs the built binary.
set(D2TSC_TEST_LIBS d2tsc_estimation)
# One CTest entry per binary, not per test: every test of a suite shares the
# suite's simulations, and a process per test would run them again.
function(d2tsc_add_end_to_end_test name source)
  if(D2TSC_BUILD_TESTS)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE ${D2TSC_TEST_LIBS} GTest::gtest_main)
    add_dependencies(${name} d2tsc)
    target_compile_definitions(${name} PRIVATE D2TSC_BINARY="$<TARGET_FILE:d2tsc>")
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES
      ENVIRONMENT "D2TSC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endif()
endfunction()
d2tsc_add_end_to_end_test(end_to_end_test infer_end_to_end_test.cc)
d2tsc_add_end_to_end_test(simulate_end_to_end_test simulate_end_to_end_test.cc)
d2tsc_add_end_to_end_test(calibrate_end_to_end_test calibrate_end_to_end_test.cc)
d2tsc_add_end_to_end_test(rl_end_to_end_test rl_end_to_end_test.cc)
d2tsc_add_end_to_end_test(io_end_to_end_test io_end_to_end_test.cc)
if(D2TSC_BUILD_TESTS)
  target_link_libraries(io_end_to_end_test PRIVATE nlohmann_json::nlohmann_json)
endif()
