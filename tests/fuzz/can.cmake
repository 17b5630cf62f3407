# Fuzzers for hal/can. The parser's source is compiled into the fuzzer so that it carries the
# fuzzer's coverage instrumentation and sanitizers (the pkc_hal_can library is built without).
pkc_add_fuzzer(fuzz_candump_log
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_candump_log.cpp
    ${PROJECT_SOURCE_DIR}/hal/can/candump_log.cpp
  LIBS pkc_hal)
