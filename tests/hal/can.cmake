# tests/hal/can: CAN frames, candump logs, SocketCAN seam, recorder and replay.
# External tools for the interoperability tests; a test skips (GTEST_SKIP) when one is missing.
find_program(PKC_LOG2ASC_PROGRAM log2asc)
find_program(PKC_ASC2LOG_PROGRAM asc2log)
# Debian's python3-can is installed for the system interpreter, not necessarily for a python3 on PATH.
find_program(PKC_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(pkc_python_with_can "")
if(PKC_SYSTEM_PYTHON3)
  execute_process(COMMAND ${PKC_SYSTEM_PYTHON3} -c "import can" RESULT_VARIABLE pkc_import_can
                  OUTPUT_QUIET ERROR_QUIET)
  if(pkc_import_can EQUAL 0)
    set(pkc_python_with_can ${PKC_SYSTEM_PYTHON3})
  endif()
endif()
foreach(tool PKC_LOG2ASC_PROGRAM PKC_ASC2LOG_PROGRAM)
  if(NOT ${tool})
    set(${tool} "")
  endif()
endforeach()

pkc_add_test(hal_can_test
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/can/candump_log_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/can/candump_interop_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/can/socketcan_port_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/can/recording_replay_test.cpp
  LIBS pkc_hal_can
  LABELS hal)
target_compile_definitions(hal_can_test PRIVATE
  PKC_CAN_FIXTURE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/can/fixtures"
  PKC_LOG2ASC="${PKC_LOG2ASC_PROGRAM}"
  PKC_ASC2LOG="${PKC_ASC2LOG_PROGRAM}"
  PKC_PYTHON_WITH_CAN="${pkc_python_with_can}")

if(PKC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(hal_can_bench ${CMAKE_CURRENT_SOURCE_DIR}/can/can_log_bench.cpp)
  target_link_libraries(hal_can_bench PRIVATE pkc_hal_can pkc_warnings benchmark::benchmark)
endif()
