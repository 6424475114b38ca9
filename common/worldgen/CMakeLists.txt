# World generator: random scenarios by family (rimp generate, rimp batch --generated, the bar).
# Plain C++ and Eigen on top of the scenario structs; no DDS. Every world is written to YAML,
# read back by the scenario loader and checked solvable on a grid before it is returned.
add_library(rimp_worldgen src/generate.cpp src/solvability.cpp src/yaml_writer.cpp)
add_library(rimp::worldgen ALIAS rimp_worldgen)
target_include_directories(rimp_worldgen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rimp_worldgen PUBLIC rimp::scenario rimp::geometry Eigen3::Eigen PRIVATE rimp_warnings)
