add_executable(test_dds test_dds.cpp)
target_link_libraries(test_dds PRIVATE rimp::dds GTest::gtest_main rimp_warnings)
target_compile_definitions(test_dds PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Each test process uses its own domain (RIMP_TEST_DOMAIN_BASE + offset in the test).
gtest_discover_tests(test_dds DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds)

if(RIMP_BUILD_BENCHMARKS)
  # Two processes (the binary starts itself again with --pong); prints figures, asserts nothing.
  add_executable(bench_dds bench_dds.cpp)
  target_link_libraries(bench_dds PRIVATE rimp::dds rimp_warnings)
  target_compile_definitions(bench_dds PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
