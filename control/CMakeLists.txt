# control/: robot kinematics, differential IK, objectives, collision, the PKC transcriptions.
add_library(pkc_control INTERFACE)
target_include_directories(pkc_control INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(pkc_control INTERFACE pkc_optim Eigen3::Eigen)
set_property(GLOBAL APPEND PROPERTY PKC_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/instantiations.cpp)
set_property(GLOBAL APPEND PROPERTY PKC_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/collision/instantiations.cpp)
set_property(GLOBAL APPEND PROPERTY PKC_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pkc/instantiations.cpp)
set_property(GLOBAL APPEND PROPERTY PKC_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pkc/instantiations_planar4.cpp)
set_property(GLOBAL APPEND PROPERTY PKC_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pkc/instantiations_transcriptions.cpp)
