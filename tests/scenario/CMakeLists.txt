add_executable(test_scenario test_scenario.cpp)
target_link_libraries(test_scenario PRIVATE rimp::scenario GTest::gtest_main rimp_warnings)
# The shipped scenarios are found from the source tree.
target_compile_definitions(test_scenario PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(test_scenario DISCOVERY_TIMEOUT 60)

if(RIMP_FUZZ)
  add_executable(fuzz_scenario fuzz_scenario.cpp)
  target_compile_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_scenario PRIVATE rimp::scenario rimp_warnings)
endif()
