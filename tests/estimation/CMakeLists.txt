add_executable(test_estimation test_kalman.cpp test_camera_model.cpp)
target_link_libraries(test_estimation PRIVATE rimp::estimation GTest::gtest_main rimp_warnings)
gtest_discover_tests(test_estimation DISCOVERY_TIMEOUT 60)
