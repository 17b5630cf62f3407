# Swept-sphere distances, the collision world and the collision-avoidance objective l_CA.
set(pkc_collision_dir ${CMAKE_CURRENT_SOURCE_DIR}/collision)

pkc_add_test(collision_geometry_test
  SOURCES ${pkc_collision_dir}/segment_distance_test.cpp
          ${pkc_collision_dir}/box_distance_test.cpp
          ${pkc_collision_dir}/distance_properties_test.cpp
  LIBS pkc_control)

