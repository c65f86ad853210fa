add_executable(d2tsc
  d2tsc.cc
  infer_command.cc
  program_options_util.cc
  progress_bar.cc
  synth_command.cc
)
target_link_libraries(d2tsc PRIVATE d2tsc_estimation Boost::program_options)
