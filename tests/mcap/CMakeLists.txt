add_executable(test_mcap test_mcap.cpp)
target_link_libraries(test_mcap PRIVATE rimp::mcap GTest::gtest_main rimp_warnings)
gtest_discover_tests(test_mcap DISCOVERY_TIMEOUT 60 PROPERTIES LABELS mcap)
