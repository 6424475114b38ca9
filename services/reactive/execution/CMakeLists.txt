# Action execution of the reactive controller: GraspObject / ReleaseObject / Fix mode, online
# belief, replanning conditions. Plain types; rimp-reactive and in-process tests wrap it.
if(NOT TARGET rimp_reactive OR NOT TARGET rimp_informative OR NOT TARGET rimp_estimation)
  return()  # a partial build (RIMP_EXCLUDE) without its dependencies
endif()
add_library(rimp_reactive_execution src/action_executor.cpp)
add_library(rimp::reactive_execution ALIAS rimp_reactive_execution)
target_include_directories(rimp_reactive_execution PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rimp_reactive_execution
  PUBLIC rimp::reactive rimp::informative rimp::geometry Eigen3::Eigen
  PRIVATE rimp::estimation spdlog::spdlog rimp_warnings)
