# Two executables from one set of commands: d2tsc, without LibTorch (whose
# loading costs about 0.7 s at every start), and d2tsc-torch beside it,
# with every command; d2tsc runs d2tsc-torch for train and for simulate
# --policy.
add_library(d2tsc_commands STATIC
  calibrate_command.cc
  dataset_command.cc
  evaluate_command.cc
  exit_codes.cc
  detector_inputs.cc
  infer_command.cc
  infer_run.cc
  infer_settings.cc
  label_command.cc
  label_manifest.cc
  mpi_shard_schedule.cc
  program_options_util.cc
  progress_bar.cc
  shard_schedule.cc
  record_command.cc
  split_command.cc
  report_command.cc
  synth_command.cc
  validate_command.cc
)
target_link_libraries(d2tsc_commands PUBLIC d2tsc_estimation d2tsc_fd_calibration d2tsc_rl d2tsc_sumo Boost::program_options)

add_executable(d2tsc d2tsc.cc simulate_command.cc)
d2tsc_link_openblas_first(d2tsc)
target_link_libraries(d2tsc PRIVATE d2tsc_commands)

add_executable(d2tsc-torch d2tsc.cc simulate_command.cc train_command.cc)
target_compile_definitions(d2tsc-torch PRIVATE D2TSC_WITH_TORCH)
d2tsc_link_openblas_first(d2tsc-torch)
target_link_libraries(d2tsc-torch PRIVATE d2tsc_commands d2tsc_rl_torch)
# d2tsc runs it: it is built whenever d2tsc is.
add_dependencies(d2tsc d2tsc-torch)

# The cluster path of d2tsc label (Open MPI's C API); without MPI the
# command runs in one process and --mpi on is refused.
# The C API alone, from C++: no MPI-2 C++ bindings.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_compile_definitions(d2tsc_commands PRIVATE D2TSC_HAVE_MPI)
  target_link_libraries(d2tsc_commands PUBLIC MPI::MPI_CXX)
endif()
