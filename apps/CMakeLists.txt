add_executable(d2tsc
  calibrate_command.cc
  d2tsc.cc
  dataset_command.cc
  evaluate_command.cc
  exit_codes.cc
  detector_inputs.cc
  infer_command.cc
  program_options_util.cc
  progress_bar.cc
  simulate_command.cc
  report_command.cc
  synth_command.cc
  train_command.cc
  validate_command.cc
)
d2tsc_link_openblas_first(d2tsc)
target_link_libraries(d2tsc PRIVATE d2tsc_estimation d2tsc_fd_calibration d2tsc_rl d2tsc_sumo Boost::program_options)
