# tests/hal: CiA 402 master, protocol codecs, bit timing, bus-load budget, loopback simulation
pkc_add_test(pkc_hal_canopen_tests
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/canopen/bus_load_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/canopen/frame_bits_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/canopen/joint_scale_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/canopen/protocol_test.cpp
  LIBS pkc_hal_canopen
  LABELS hal)

pkc_add_test(pkc_hal_sim_tests
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/sim/virtual_can_bus_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/sim/simulated_drive_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/sim/panda_loopback_test.cpp
  LIBS pkc_hal_sim
  LABELS hal)

if(PKC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(pkc_hal_canopen_bench ${CMAKE_CURRENT_SOURCE_DIR}/canopen/joint_interface_bench.cpp)
  target_link_libraries(pkc_hal_canopen_bench PRIVATE pkc_hal_canopen pkc_warnings benchmark::benchmark)
endif()
