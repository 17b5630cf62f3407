# tests/firmware: buffers, executive, servo and MPC tasks, the Linux real-time backend.
pkc_add_test(firmware_buffer_test SOURCES triple_buffer_test.cpp LIBS pkc_firmware)
pkc_add_test(firmware_buffer_stress_test SOURCES triple_buffer_stress_test.cpp LIBS pkc_firmware Threads::Threads
  LABELS concurrency)
pkc_add_test(firmware_executive_test SOURCES executive_parts_test.cpp release_times_test.cpp LIBS pkc_firmware)
pkc_add_test(firmware_runtime_test
  SOURCES determinism_test.cpp fault_injection_test.cpp servo_test.cpp no_heap_test.cpp
  LIBS pkc_firmware)
pkc_add_test(firmware_realtime_test SOURCES linux_realtime_test.cpp LIBS pkc_firmware_runtime LABELS concurrency)
