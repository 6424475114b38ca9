# rimp-reactive: the DDS process around the reactive controller and its action executor.
if(NOT TARGET rimp_reactive_execution OR NOT TARGET rimp_dds)
  return()
endif()
add_executable(rimp-reactive main.cpp convert.cpp timing.cpp)
target_link_libraries(rimp-reactive PRIVATE rimp::reactive_execution rimp::scenario rimp::dds rimp::app_cli rimp_warnings)
