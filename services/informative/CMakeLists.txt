# The informative planner library (information tree over (x, Sigma)); the DDS process main.cpp
# wraps it.
add_library(rimp_informative
  src/collision_map.cpp
  src/plan_request.cpp
  src/planning_context.cpp
  src/information_tree.cpp
  src/exact_oracle.cpp
  src/rig_tree.cpp
  src/informative_planner.cpp)
add_library(rimp::informative ALIAS rimp_informative)
target_include_directories(rimp_informative PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rimp_informative
  PUBLIC rimp::estimation rimp::geometry rimp_ompl Eigen3::Eigen
  PRIVATE fcl spdlog::spdlog nlohmann_json::nlohmann_json rimp_warnings)
