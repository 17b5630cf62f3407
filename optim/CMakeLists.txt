# optim/: numerical optimisation, knows nothing of robots.
add_library(pkc_optim INTERFACE)
target_include_directories(pkc_optim INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(pkc_optim INTERFACE Eigen3::Eigen)
# Large fixed-size workspaces (an MPC's constraint Jacobian is ~0.5 MB) live in static storage,
# never on the stack; lift Eigen's size guard that assumes every fixed-size object is a local.
target_compile_definitions(pkc_optim INTERFACE EIGEN_STACK_ALLOCATION_LIMIT=0)

# Explicit instantiations at the Panda MPC size and a small size, compiled under the core's rules.
set_property(GLOBAL APPEND PROPERTY PKC_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/instantiations.cpp)
