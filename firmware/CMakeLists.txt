# firmware/: the executive, the servo and MPC tasks, buffers, targets and host tools.
add_subdirectory(tools)
