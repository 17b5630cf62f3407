# tests/optim
pkc_add_test(pkc_optim_hs_tests
  SOURCES hs_collection_test.cpp
  LIBS pkc_optim
  LABELS optim)
pkc_add_test(pkc_optim_tests
  SOURCES all_finite_test.cpp dual_active_set_qp_test.cpp damped_bfgs_test.cpp inverse_factor_update_test.cpp
    limited_memory_bfgs_test.cpp
    sqp_solver_test.cpp
  LIBS pkc_optim
  LABELS optim)

if(PKC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
