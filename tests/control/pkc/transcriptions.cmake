# Direct collocation, the indirect gradient method (control/pkc) and the generic optimisation
# pieces they bring: nonlinear conjugate gradients and forward-difference derivatives (optim/).
pkc_add_test(optim_cg_fd_test
  SOURCES ${PROJECT_SOURCE_DIR}/tests/optim/conjugate_gradient_test.cpp
          ${PROJECT_SOURCE_DIR}/tests/optim/forward_difference_problem_test.cpp
  LIBS pkc_optim
  LABELS optim)

pkc_add_test(control_transcriptions_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/collocation_problem_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/indirect_gradient_method_test.cpp
  LIBS pkc_control
  LABELS control)
