add_executable(test_geometry test_polygon.cpp test_grid_search.cpp)
target_link_libraries(test_geometry PRIVATE rimp::geometry GTest::gtest_main rimp_warnings)
gtest_discover_tests(test_geometry DISCOVERY_TIMEOUT 30)
