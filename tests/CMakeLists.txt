# End-to-end tests of the d2tsc tool.
set(D2TSC_TEST_LIBS d2tsc_estimation)
d2tsc_add_test(end_to_end_test infer_end_to_end_test.cc)
if(TARGET end_to_end_test)
  add_dependencies(end_to_end_test d2tsc)
  target_compile_definitions(end_to_end_test PRIVATE D2TSC_BINARY="$<TARGET_FILE:d2tsc>")
endif()
