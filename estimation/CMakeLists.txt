add_library(d2tsc_estimation
  ceres_fit.cc
  csv_reader.cc
  detector_log.cc
  estimate_writer.cc
  gp_likelihood.cc
  input_error.cc
  intersection.cc
  lane_cycle.cc
  lane_cycle_fit.cc
  mcmc_diagnostics.cc
  mh_sampler.cc
  process_memory.cc
  reject_log.cc
  reward.cc
  reward_inference.cc
  shockwave.cc
  synthetic_data.cc
  validation.cc
  audit_report.cc
  svg_plot.cc
)
target_include_directories(d2tsc_estimation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(d2tsc_estimation
  PUBLIC Eigen3::Eigen Threads::Threads Ceres::ceres
  PRIVATE nlohmann_json::nlohmann_json Boost::headers)

set(D2TSC_TEST_LIBS d2tsc_estimation)
d2tsc_add_test(estimation_test
  ceres_fit_test.cc
  smooth_queue_model_test.cc
  detector_log_test.cc
  gp_likelihood_test.cc
  intersection_test.cc
  lane_cycle_test.cc
  lane_cycle_fit_test.cc
  mcmc_diagnostics_test.cc
  queue_model_test.cc
  reward_test.cc
  shockwave_test.cc
)

if(D2TSC_BUILD_BENCHMARKS)
  # The shared main of the benchmark executables (allocator settings).
  add_library(d2tsc_benchmark_main OBJECT benchmark_main.cc)
  target_link_libraries(d2tsc_benchmark_main PRIVATE d2tsc_estimation benchmark::benchmark)
  add_executable(estimation_benchmark estimation_benchmark.cc)
  target_link_libraries(estimation_benchmark PRIVATE d2tsc_estimation benchmark::benchmark d2tsc_benchmark_main)
endif()
