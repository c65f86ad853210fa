# The offline dataset, plan actions and state features need no LibTorch:
# the d2tsc binary links them. LibTorch from Debian (libtorch-dev 1.13, CPU)
# is in d2tsc_rl_torch only (the learners and the policy controller), which
# d2tsc-torch links; torch/torch.h is included by its files and the rl tests
# only: each such file takes about 17 s and 1 GB to compile.
add_library(d2tsc_rl
  offline_dataset.cc
  offline_learner_config.cc
  plan_action.cc
  state_features.cc
)
target_include_directories(d2tsc_rl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(d2tsc_rl
  PUBLIC d2tsc_estimation d2tsc_sumo
  PRIVATE nlohmann_json::nlohmann_json)
add_library(d2tsc_rl_torch
  learner_state.cc
  learners/bc.cc
  learners/cql.cc
  learners/in_sample_step.cc
  learners/iql.cc
  learners/sql.cc
  learners/td3bc.cc
  networks.cc
  offline_learner.cc
  plan_distribution.cc
  policy_controller.cc
)
target_link_libraries(d2tsc_rl_torch
  PUBLIC d2tsc_rl
  PRIVATE torch nlohmann_json::nlohmann_json)
# torch/torch.h parsed once for the library's files, not once per file.
target_precompile_headers(d2tsc_rl_torch PRIVATE <torch/torch.h>)

set(D2TSC_TEST_LIBS d2tsc_rl_torch torch)
d2tsc_add_test(rl_test
  offline_learner_test.cc
  plan_action_test.cc
  plan_distribution_test.cc
  offline_dataset_test.cc
  policy_controller_test.cc
)
if(TARGET rl_test)
  d2tsc_link_openblas_first(rl_test)
endif()

if(D2TSC_BUILD_BENCHMARKS)
  add_executable(rl_benchmark rl_benchmark.cc)
  target_link_libraries(rl_benchmark PRIVATE d2tsc_rl_torch benchmark::benchmark d2tsc_benchmark_main)
  # The BLAS d2tsc-torch trains on, so the benchmark measures what it runs.
  d2tsc_link_openblas_first(rl_benchmark)
endif()
