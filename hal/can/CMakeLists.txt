# hal/can: frame, port, SocketCAN, candump logs, recorder, replay
add_library(pkc_hal_can STATIC
  can_error_frame.cpp
  candump_log.cpp
  recording_can_port.cpp
  replay_can_port.cpp
  socketcan_port.cpp)
target_link_libraries(pkc_hal_can PUBLIC pkc_hal PRIVATE pkc_warnings)
