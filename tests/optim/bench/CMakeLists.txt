# pkc-sqp-bench: the in-house SQP against NLopt's SLSQP on the HS set (NLopt optional).
find_package(NLopt CONFIG QUIET)
add_executable(pkc-sqp-bench sqp_bench.cpp)
target_link_libraries(pkc-sqp-bench PRIVATE pkc_optim pkc_warnings)
target_include_directories(pkc-sqp-bench PRIVATE ${PROJECT_SOURCE_DIR})
if(NLopt_FOUND)
  target_link_libraries(pkc-sqp-bench PRIVATE NLopt::nlopt)
  target_compile_definitions(pkc-sqp-bench PRIVATE PKC_HAVE_NLOPT=1)
endif()
