set(rimp_sim_test_sources
  test_triangulation.cpp
  test_unicycle.cpp
  test_world.cpp
  test_motion.cpp
  test_sensors.cpp
  test_gripper.cpp
  test_determinism.cpp
  test_randomize.cpp
  test_placement.cpp)
# The shipped-scenario smoke test needs the YAML loader; the unit tests build scenarios in code.
if(TARGET rimp_scenario)
  list(APPEND rimp_sim_test_sources test_shipped_scenarios.cpp)
endif()
add_executable(test_sim ${rimp_sim_test_sources})
target_link_libraries(test_sim PRIVATE rimp::sim GTest::gtest_main rimp_warnings)
if(TARGET rimp_scenario)
  target_link_libraries(test_sim PRIVATE rimp::scenario)
  target_compile_definitions(test_sim PRIVATE RIMP_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../deploy/scenarios")
endif()
gtest_discover_tests(test_sim DISCOVERY_TIMEOUT 60)

if(RIMP_BUILD_BENCHMARKS AND TARGET rimp_scenario)
  add_executable(bench_sim bench_sim.cpp)
  target_link_libraries(bench_sim PRIVATE rimp::sim rimp::scenario rimp_warnings)
  target_compile_definitions(bench_sim PRIVATE RIMP_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../deploy/scenarios")
endif()
