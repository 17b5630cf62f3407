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

# The core cross-compiled for Cortex-M7 references no heap, exception or guarded-static symbol
# (part of the core check; sanitizer builds leave it to the plain test build).
if(PKC_BUILD_CORE_CHECK)
  get_property(pkc_core_sources GLOBAL PROPERTY PKC_CORE_SOURCES)
  add_test(NAME CoreCrossCompile.NoHeapSymbolsOnCortexM7
    COMMAND ${PROJECT_SOURCE_DIR}/toolchain/check-core-symbols ${EIGEN3_INCLUDE_DIR} ${PROJECT_SOURCE_DIR} ${pkc_core_sources})
  add_test(NAME CoreCrossCompile.CheckerRejectsEigenLdlt
    COMMAND ${PROJECT_SOURCE_DIR}/toolchain/check-core-symbols ${EIGEN3_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/support/ldlt_probe.cpp)
  # Passes on the checker's rejection of the probe's heap symbols only, not on any failure (a
  # missing compiler, a probe that no longer compiles).
  set_tests_properties(CoreCrossCompile.CheckerRejectsEigenLdlt PROPERTIES
    PASS_REGULAR_EXPRESSION "FAIL tests/support/ldlt_probe\\.cpp: references [^\n]*malloc")
endif()
