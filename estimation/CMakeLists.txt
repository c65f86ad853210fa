# Reward inference, one folder per stage of the data flow (DESIGN.md §2):
#   io/         intersection.json, the detector CSVs, rejects, estimate files
#   cycles/     lane-cycles and the split of interval flows over them
#   model/      queuing models, GP likelihood, shockwave queue and delay
#   inference/  samplers, diagnostics, the Ceres fit, the batch labeller
#   rewards/    rewards per flow interval
#   engineering/ HCM measures: control delay, LOS, v/c, percentile queues
#   uncertainty/ predictive intervals with the model's error, calibrated
#               offline on simulated days
#   validation/ ground-truth comparison and model-generated days
#   report/     the HTML audit report
add_library(d2tsc_estimation
  io/csv_reader.cc
  io/detector_log.cc
  io/estimate_writer.cc
  io/export_checks.cc
  io/input_error.cc
  io/intersection.cc
  io/csv_metadata.cc
  io/export_split.cc
  io/output_file.cc
  io/reject_log.cc
  io/run_record.cc
  cycles/lane_cycle.cc
  model/gp_kernels.cc
  model/gp_likelihood.cc
  model/shockwave.cc
  inference/ceres_fit.cc
  inference/fit_input_dump.cc
  inference/gp_kernel_fit.cc
  inference/lane_cycle_fit.cc
  inference/mcmc_diagnostics.cc
  inference/radix_order.cc
  inference/mh_sampler.cc
  inference/copula_proposal.cc
  inference/copula_proposal_batch.cc
  inference/normal_block.cc
  inference/copula_sampler.cc
  inference/r0_stretch.cc
  inference/newell_ceres_fit.cc
  inference/newell_density_batch.cc
  inference/newell_cycle_density.cc
  inference/newell_fit.cc
  inference/newell_options.cc
  inference/newell_quantities.cc
  inference/newell_quantities_batch.cc
  inference/process_memory.cc
  inference/reward_inference.cc
  rewards/reward.cc
  engineering/performance_measures.cc
  uncertainty/calibration_fit.cc
  uncertainty/interval_calibration.cc
  uncertainty/interval_calibration_ceres_default.cc
  uncertainty/interval_calibration_default.cc
  uncertainty/predictive_intervals.cc
  validation/clustered_share.cc
  validation/synthetic_data.cc
  validation/validation.cc
  report/audit_report.cc
  report/engineering_section.cc
  report/lane_verdict.cc
  report/svg_plot.cc
)
target_include_directories(d2tsc_estimation PUBLIC ${PROJECT_SOURCE_DIR})
# Highway's targets include AVX-512 with the Ice Lake extensions, which a
# -march=native build on such a CPU has as its baseline (Highway requires
# the baseline among the targets of every file that includes it).
target_compile_definitions(d2tsc_estimation PUBLIC HWY_WANT_AVX3_DL)
target_link_libraries(d2tsc_estimation
  PUBLIC Eigen3::Eigen Threads::Threads Ceres::ceres
  PRIVATE nlohmann_json::nlohmann_json Boost::headers NLopt::nlopt_cxx hwy::hwy)

set(D2TSC_TEST_LIBS d2tsc_estimation hwy::hwy)
d2tsc_add_test(estimation_test
  io/csv_reader_test.cc
  io/estimate_writer_test.cc
  io/output_file_test.cc
  io/run_record_test.cc
  io/export_split_test.cc
  report/lane_verdict_test.cc
  report/svg_plot_test.cc
  report/audit_report_test.cc
  report/engineering_section_test.cc
  engineering/performance_measures_test.cc
  uncertainty/interval_calibration_test.cc
  io/detector_log_test.cc
  io/intersection_test.cc
  cycles/lane_cycle_test.cc
  model/gp_kernels_test.cc
  model/gp_likelihood_test.cc
  model/newell_model_test.cc
  model/queue_model_test.cc
  model/shockwave_test.cc
  model/smooth_queue_model_test.cc
  inference/ceres_fit_test.cc
  inference/gp_kernel_fit_test.cc
  inference/lane_cycle_fit_test.cc
  inference/mcmc_diagnostics_test.cc
  inference/mh_sampler_test.cc
  inference/copula_proposal_test.cc
  inference/r0_stretch_test.cc
  validation/clustered_share_test.cc
  validation/synthetic_data_test.cc
  inference/radix_order_test.cc
  inference/unit_uniform_test.cc
  inference/sample_covariance_test.cc
  inference/normal_block_test.cc
  inference/copula_sampler_test.cc
  inference/newell_sbc_test.cc
  inference/newell_fit_test.cc
  inference/newell_density_batch_test.cc
  inference/newell_quantities_batch_test.cc
  inference/fit_input_dump_test.cc
  rewards/reward_test.cc
)
if(D2TSC_BUILD_TESTS)
  target_link_libraries(estimation_test PRIVATE nlohmann_json::nlohmann_json)
endif()

if(D2TSC_BUILD_BENCHMARKS)
  # The shared main of the benchmark executables (allocator settings).
  add_library(d2tsc_benchmark_main OBJECT inference/benchmark_main.cc)
  target_link_libraries(d2tsc_benchmark_main PRIVATE d2tsc_estimation benchmark::benchmark)
  add_executable(estimation_benchmark inference/estimation_benchmark.cc)
  target_link_libraries(estimation_benchmark PRIVATE d2tsc_estimation benchmark::benchmark d2tsc_benchmark_main)
endif()
