# libFuzzer target for the CANopen frame decoders and the master's receive path. The sources
# are compiled into the fuzzer (not linked from pkc_hal_canopen) so they carry its coverage
# instrumentation. Run: build/fuzz/tests/fuzz/pkc_fuzz_canopen_decoders -max_total_time=60
set(pkc_canopen_dir ${PROJECT_SOURCE_DIR}/hal/canopen)
pkc_add_fuzzer(pkc_fuzz_canopen_decoders
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/canopen_decoders_fuzzer.cpp
    ${pkc_canopen_dir}/can_frame_bits.cpp
    ${pkc_canopen_dir}/cia402_master.cpp
    ${pkc_canopen_dir}/cia402_state.cpp
    ${pkc_canopen_dir}/emcy.cpp
    ${pkc_canopen_dir}/joint_scale.cpp
    ${pkc_canopen_dir}/nmt.cpp
    ${pkc_canopen_dir}/pdo_layout.cpp
    ${pkc_canopen_dir}/sdo.cpp
    ${pkc_canopen_dir}/setup_sequence.cpp
  LIBS pkc_hal)
