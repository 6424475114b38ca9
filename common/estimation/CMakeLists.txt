add_library(rimp_estimation src/spd.cpp src/camera_model.cpp src/kalman.cpp src/riccati_map.cpp
  src/negative_information.cpp)
add_library(rimp::estimation ALIAS rimp_estimation)
target_include_directories(rimp_estimation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                  ${CMAKE_CURRENT_SOURCE_DIR}/../scenario/include)
target_link_libraries(rimp_estimation PUBLIC rimp::geometry Eigen3::Eigen PRIVATE rimp_warnings)
