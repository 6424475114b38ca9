# Action execution of the reactive controller: the executor (a small state machine) and its
# parts, one header and one source each: belief tracker, sensed map, replan monitor, progress
# checker, global guide, and the behaviours (grasp, carry/release, disassemble, recovery).
# Plain types; rimp-reactive and in-process tests wrap it.
if(NOT TARGET rimp_reactive OR NOT TARGET rimp_plan OR NOT TARGET rimp_estimation)
  return()  # a partial build (RIMP_EXCLUDE) without its dependencies
endif()
add_library(rimp_reactive_execution
  src/action_executor.cpp
  src/executor_params.cpp
  src/belief_tracker.cpp
  src/sensed_map.cpp
  src/replan_monitor.cpp
  src/guide.cpp
  src/execution_context.cpp
  src/reconcile.cpp
  src/behaviours/grasp.cpp
  src/behaviours/carry_release.cpp
  src/behaviours/disassemble.cpp
  src/behaviours/recovery.cpp)
add_library(rimp::reactive_execution ALIAS rimp_reactive_execution)
target_include_directories(rimp_reactive_execution PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rimp_reactive_execution
  PUBLIC rimp::reactive rimp::plan rimp::geometry rimp::scenario Eigen3::Eigen
  PRIVATE rimp::estimation spdlog::spdlog rimp_warnings)
