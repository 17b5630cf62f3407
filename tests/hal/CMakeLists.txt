# tests/hal
include(${CMAKE_CURRENT_SOURCE_DIR}/can.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/canopen.cmake OPTIONAL)
