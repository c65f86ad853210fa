# The SUMO bridge: scenario, closed loop through libsumo, controllers.
add_library(d2tsc_sumo closed_loop.cc lane_cycle_truth.cc lane_observer.cc
            incoming_lanes.cc junction_recorder.cc net_intersection.cc queue_truth.cc scenario.cc
            signal_controller.cc
            time_of_day_plans.cc)
target_include_directories(d2tsc_sumo PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(d2tsc_sumo PUBLIC d2tsc_estimation SUMO::libsumocpp)

set(D2TSC_TEST_LIBS d2tsc_sumo)
d2tsc_add_test(sumo_test signal_controller_test.cc scenario_test.cc
               queue_truth_test.cc lane_cycle_truth_test.cc)
# libsumo holds one simulation per process: its own executable.
d2tsc_add_test(sumo_truth_test queue_truth_sumo_test.cc)
d2tsc_add_test(net_intersection_test net_intersection_test.cc)
