# optim/: numerical optimisation, knows nothing of robots.
add_library(pkc_optim INTERFACE)
target_include_directories(pkc_optim INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(pkc_optim INTERFACE Eigen3::Eigen)
