add_executable(test_sim
  test_triangulation.cpp
  test_unicycle.cpp
  test_world.cpp
  test_motion.cpp
  test_sensors.cpp
  test_gripper.cpp
  test_determinism.cpp)
target_link_libraries(test_sim PRIVATE rimp::sim GTest::gtest_main rimp_warnings)
gtest_discover_tests(test_sim DISCOVERY_TIMEOUT 60)
