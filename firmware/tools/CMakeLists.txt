# Host tools: they sit on top of the core and are never part of it.

# pkc-bench: the seed's benchmark on shared/spec/benchmarks.md (B1–B4), NLopt SLSQP as baseline.
find_package(NLopt CONFIG)
if(NLopt_FOUND)
  add_executable(pkc-bench
    bench/pkc_bench.cpp bench/machine.cpp bench/report.cpp bench/obstacle_scenario.cpp
    bench/b1_random_trajectories.cpp bench/b1_methods.cpp bench/b1_transcriptions.cpp
    bench/b2_obstacle_gradients.cpp bench/b3_manipulability.cpp bench/b4_smoothness.cpp)
  target_link_libraries(pkc-bench PRIVATE pkc_control pkc_warnings NLopt::nlopt)
else()
  message(STATUS "NLopt not found: pkc-bench (which compares against NLopt SLSQP) is not built")
endif()

# Loopback-simulation demo (the sim preset's run-demo target runs it).
add_executable(pkc-demo pkc_demo.cpp)
target_link_libraries(pkc-demo PRIVATE pkc_firmware pkc_hal_sim pkc_warnings)
add_custom_target(run-demo COMMAND pkc-demo DEPENDS pkc-demo USES_TERMINAL)
