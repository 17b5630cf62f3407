# hal/sim: virtual CAN bus with bit timing, simulated CiA 402 drives
add_library(pkc_hal_sim STATIC
  loopback_drive_network.cpp
  simulated_drive.cpp
  virtual_can_bus.cpp)
target_link_libraries(pkc_hal_sim PUBLIC pkc_hal_canopen PRIVATE pkc_warnings)
