# hal/: CAN frames and ports, CiA 402 master, SocketCAN, loopback simulation, replay.
# Knows neither control/ nor optim/.
add_library(pkc_hal INTERFACE)
target_include_directories(pkc_hal INTERFACE ${PROJECT_SOURCE_DIR})
add_subdirectory(can)
add_subdirectory(canopen)
add_subdirectory(sim)
