# tests/firmware: buffers, executive, servo and MPC tasks, the Linux real-time backend.
pkc_add_test(firmware_buffer_test SOURCES triple_buffer_test.cpp LIBS pkc_firmware)
pkc_add_test(firmware_buffer_stress_test SOURCES triple_buffer_stress_test.cpp LIBS pkc_firmware Threads::Threads
  LABELS concurrency)
pkc_add_test(firmware_executive_test SOURCES executive_parts_test.cpp release_times_test.cpp LIBS pkc_firmware)
pkc_add_test(firmware_runtime_test
  SOURCES determinism_test.cpp fault_injection_test.cpp servo_test.cpp no_heap_test.cpp
  LIBS pkc_firmware)
pkc_add_test(firmware_realtime_test SOURCES linux_realtime_test.cpp LIBS pkc_firmware_runtime LABELS concurrency)
pkc_add_test(firmware_pkc_planner_test SOURCES pkc_planner_test.cpp LIBS pkc_firmware)
pkc_add_test(firmware_command_integrator_test SOURCES command_integrator_test.cpp LIBS pkc_firmware)
if(TARGET pkc_panda_session)
  pkc_add_test(firmware_replay_test SOURCES replay_test.cpp LIBS pkc_panda_session)
  target_compile_definitions(firmware_replay_test PRIVATE PKC_REPLAY_EXECUTABLE="$<TARGET_FILE:pkc-replay>"
    PKC_DEMO_EXECUTABLE="$<TARGET_FILE:pkc-demo>")
  add_dependencies(firmware_replay_test pkc-replay pkc-demo)
  find_package(nlohmann_json 3 REQUIRED)
  pkc_add_test(firmware_run_report_test SOURCES run_report_test.cpp LIBS pkc_panda_session nlohmann_json::nlohmann_json)
endif()
if(TARGET pkc-bench)
  pkc_add_test(firmware_bench_statistics_test SOURCES bench_statistics_test.cpp)
  pkc_add_test(firmware_bench_tool_test SOURCES bench_tool_test.cpp)
  target_compile_definitions(firmware_bench_tool_test PRIVATE PKC_BENCH_EXECUTABLE="$<TARGET_FILE:pkc-bench>")
  add_dependencies(firmware_bench_tool_test pkc-bench)
endif()
