# pkc-sqp-bench: the in-house SQP against NLopt's SLSQP on the HS set (NLopt optional).
find_package(NLopt CONFIG QUIET)
add_executable(pkc-sqp-bench sqp_bench.cpp)
target_link_libraries(pkc-sqp-bench PRIVATE pkc_optim pkc_warnings)
target_include_directories(pkc-sqp-bench PRIVATE ${PROJECT_SOURCE_DIR})
if(NLopt_FOUND)
  target_link_libraries(pkc-sqp-bench PRIVATE NLopt::nlopt)
  target_compile_definitions(pkc-sqp-bench PRIVATE PKC_HAVE_NLOPT=1)
endif()

# pkc-bench-quasi-newton: refactorising the BFGS model vs updating its inverse factor (n = 98),
# and a dense vs a limited-memory quasi-Newton step (n = 204).
find_package(benchmark REQUIRED)
add_executable(pkc-bench-quasi-newton quasi_newton_bench.cpp)
target_link_libraries(pkc-bench-quasi-newton PRIVATE pkc_optim pkc_warnings benchmark::benchmark)
target_include_directories(pkc-bench-quasi-newton PRIVATE ${PROJECT_SOURCE_DIR})
