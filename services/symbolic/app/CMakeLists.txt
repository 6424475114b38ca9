# rimp-symbolic: the DDS process around the symbolic controller library.
if(NOT TARGET rimp_symbolic OR NOT TARGET rimp_dds)
  return()
endif()
add_executable(rimp-symbolic main.cpp)
target_link_libraries(rimp-symbolic PRIVATE rimp::symbolic rimp::scenario rimp::dds rimp::app_cli rimp_warnings)
