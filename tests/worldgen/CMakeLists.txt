add_executable(test_worldgen test_generate.cpp)
target_link_libraries(test_worldgen PRIVATE rimp::worldgen rimp::scenario GTest::gtest_main rimp_warnings)
gtest_discover_tests(test_worldgen DISCOVERY_TIMEOUT 60)
