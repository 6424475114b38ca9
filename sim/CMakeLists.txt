# Simulator library: ground truth, unicycle, FCL collision, range scanner, camera, gripper.
# No DDS here; rimp-sim wraps it.
add_library(rimp_sim
  src/simulator.cpp
  src/checkpoint.cpp
  src/triangulation.cpp
  src/unicycle.cpp
  src/world.cpp
  src/randomize.cpp
  src/placement.cpp)
add_library(rimp::sim ALIAS rimp_sim)
target_include_directories(rimp_sim PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_SOURCE_DIR}/../common/scenario/include)  # header only: the structs
target_link_libraries(rimp_sim
  PUBLIC rimp::geometry Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE fcl rimp_warnings)

# rimp-sim executable: the DDS edge around the library.
add_executable(rimp-sim main.cpp)
target_link_libraries(rimp-sim PRIVATE rimp::sim rimp::sim_msg rimp::scenario rimp::dds rimp::app_cli rimp_warnings)

# The simulator's readings as messages (rimp-sim and tests/dds/fuzz_seeds): the DDS edge.
add_library(rimp_sim_msg msg/src/to_msg.cpp)
add_library(rimp::sim_msg ALIAS rimp_sim_msg)
target_include_directories(rimp_sim_msg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/msg/include)
target_link_libraries(rimp_sim_msg PUBLIC rimp::sim rimp::dds PRIVATE rimp_warnings)
