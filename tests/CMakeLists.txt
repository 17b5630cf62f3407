find_package(GTest REQUIRED)

add_library(pkc_test_support STATIC support/allocation_counter.cpp)
target_include_directories(pkc_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pkc_test_support PUBLIC Eigen3::Eigen GTest::gtest GTest::gtest_main)
# Eigen's no-malloc check must be compiled into every test translation unit.
target_compile_definitions(pkc_test_support PUBLIC EIGEN_RUNTIME_NO_MALLOC)

# pkc_add_test(<name> SOURCES <files...> LIBS <targets...> [LABELS <labels...>])
function(pkc_add_test name)
  cmake_parse_arguments(arg "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE pkc_test_support pkc_warnings ${arg_LIBS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${arg_LABELS}")
endfunction()

include(GoogleTest)
add_subdirectory(optim)
add_subdirectory(control)
add_subdirectory(hal)
add_subdirectory(firmware)
