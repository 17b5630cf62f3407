# hal/canopen: CiA 301 / CiA 402 master, joint interface, bus-load budget
add_library(pkc_hal_canopen STATIC
  bus_load.cpp
  can_frame_bits.cpp
  cia402_master.cpp
  cia402_state.cpp
  emcy.cpp
  joint_scale.cpp
  nmt.cpp
  pdo_layout.cpp
  sdo.cpp
  setup_sequence.cpp)
target_link_libraries(pkc_hal_canopen PUBLIC pkc_hal PRIVATE pkc_warnings)
