# tests/control: kinematics, differential IK, objectives (foundation), collision, PKC.
include(${CMAKE_CURRENT_SOURCE_DIR}/collision.cmake OPTIONAL)

pkc_add_test(control_foundation_test
  SOURCES robot_models_test.cpp derivatives_test.cpp
  LIBS pkc_control)
