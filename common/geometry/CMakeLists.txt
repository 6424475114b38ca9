add_library(rimp_geometry src/polygon.cpp src/triangulation.cpp src/grid_search.cpp)
add_library(rimp::geometry ALIAS rimp_geometry)
target_include_directories(rimp_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rimp_geometry PUBLIC Eigen3::Eigen PRIVATE rimp_warnings)
