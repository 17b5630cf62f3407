# Host tools: they sit on top of the core and are never part of it.

# pkc-bench: the seed's benchmark on shared/spec/benchmarks.md (B1–B4), NLopt SLSQP as baseline.
if(PKC_BUILD_BENCHMARKS)
  find_package(NLopt CONFIG)
endif()
if(PKC_BUILD_BENCHMARKS AND NLopt_FOUND)
  add_executable(pkc-bench
    bench/pkc_bench.cpp bench/machine.cpp bench/report.cpp bench/obstacle_scenario.cpp
    bench/b1_random_trajectories.cpp bench/b1_methods.cpp bench/b1_transcriptions.cpp
    bench/b2_obstacle_gradients.cpp bench/b3_manipulability.cpp bench/b4_smoothness.cpp)
  target_link_libraries(pkc-bench PRIVATE pkc_control pkc_warnings NLopt::nlopt)
elseif(PKC_BUILD_BENCHMARKS)
  message(STATUS "NLopt not found: pkc-bench (which compares against NLopt SLSQP) is not built")
endif()

# The Panda session shared by pkc-demo and pkc-replay (loopback, recording, replay) and the run report.
find_package(nlohmann_json 3 REQUIRED)
add_library(pkc_panda_session STATIC panda_session.cpp run_report.cpp bench/machine.cpp)
target_link_libraries(pkc_panda_session PUBLIC pkc_firmware pkc_hal_sim pkc_hal_can
  PRIVATE nlohmann_json::nlohmann_json pkc_warnings)

# Loopback-simulation demo (the sim preset's run-demo target runs it).
add_executable(pkc-demo pkc_demo.cpp)
target_link_libraries(pkc-demo PRIVATE pkc_panda_session pkc_warnings)
add_custom_target(run-demo COMMAND pkc-demo DEPENDS pkc-demo USES_TERMINAL)

# Replays recorded CAN logs against the controller and reports the first differing frame.
add_executable(pkc-replay pkc_replay.cpp)
target_link_libraries(pkc-replay PRIVATE pkc_panda_session pkc_warnings)
