# rimp-informative: the DDS process around the informative planner library.
if(NOT TARGET rimp_informative OR NOT TARGET rimp_dds)
  return()
endif()
add_executable(rimp-informative main.cpp convert.cpp)
target_link_libraries(rimp-informative PRIVATE rimp::informative rimp::scenario rimp::dds rimp::app_cli rimp_warnings)
