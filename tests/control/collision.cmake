# Swept-sphere distances, the collision world and the collision-avoidance objective l_CA.
set(pkc_collision_dir ${CMAKE_CURRENT_SOURCE_DIR}/collision)

pkc_add_test(collision_geometry_test
  SOURCES ${pkc_collision_dir}/segment_distance_test.cpp
          ${pkc_collision_dir}/box_distance_test.cpp
          ${pkc_collision_dir}/distance_properties_test.cpp
  LIBS pkc_control)

pkc_add_test(collision_avoidance_test
  SOURCES ${pkc_collision_dir}/collision_world_test.cpp
          ${pkc_collision_dir}/collision_avoidance_test.cpp
          ${pkc_collision_dir}/planar4_obstacle_scenario_test.cpp
  LIBS pkc_control)

if(PKC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_collision ${pkc_collision_dir}/bench_collision.cpp)
  target_link_libraries(bench_collision PRIVATE pkc_control pkc_warnings benchmark::benchmark)
endif()
