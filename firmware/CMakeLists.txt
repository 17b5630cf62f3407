# firmware/: the executive, the servo and MPC tasks, buffers, targets and host tools.

# The core part (executive, tasks, buffers): header-only templates under the core's rules.
add_library(pkc_firmware INTERFACE)
target_include_directories(pkc_firmware INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(pkc_firmware INTERFACE pkc_control pkc_optim)
if(NOT PKC_CORE_ONLY)
  target_link_libraries(pkc_firmware INTERFACE pkc_hal)
endif()
set_property(GLOBAL APPEND PROPERTY PKC_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/executive/instantiations.cpp)

if(PKC_CORE_ONLY)
  return()
endif()

# The Linux real-time backend: pthreads, SCHED_FIFO, clock_nanosleep, mlockall. Not core.
find_package(Threads REQUIRED)
add_library(pkc_firmware_runtime STATIC runtime/realtime_thread.cpp runtime/memory_lock.cpp)
target_link_libraries(pkc_firmware_runtime PUBLIC pkc_firmware Threads::Threads PRIVATE pkc_warnings)

if(PKC_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
