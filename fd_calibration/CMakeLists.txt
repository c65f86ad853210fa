add_library(d2tsc_fd_calibration
  calibration_report.cc
  fd_observed_points.cc
  estimated_thetas.cc
  fd_calibration.cc
  fd_lanes_file.cc
  fd_objective.cc
)
target_include_directories(d2tsc_fd_calibration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(d2tsc_fd_calibration
  PUBLIC d2tsc_estimation
  PRIVATE NLopt::nlopt_cxx nlohmann_json::nlohmann_json)

set(D2TSC_TEST_LIBS d2tsc_fd_calibration)
d2tsc_add_test(fd_calibration_test
  fd_objective_test.cc
  fd_calibration_test.cc
  fd_lanes_file_test.cc
)
