add_executable(test_informative test_planner.cpp test_collision_map.cpp test_rig_tree.cpp)
target_link_libraries(test_informative PRIVATE rimp::informative nlohmann_json::nlohmann_json
                                               GTest::gtest_main rimp_warnings)
target_compile_definitions(test_informative PRIVATE
  RIMP_INFORMATIVE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(test_informative DISCOVERY_TIMEOUT 60)

if(RIMP_BUILD_BENCHMARKS)
  add_executable(bench_informative bench_informative.cpp)
  target_link_libraries(bench_informative PRIVATE rimp::informative nlohmann_json::nlohmann_json rimp_warnings)
  target_compile_definitions(bench_informative PRIVATE
    RIMP_INFORMATIVE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
endif()

if(RIMP_BUILD_BENCHMARKS)
  # Writes ompl::tools::Benchmark logs under runs/bench_informative_hard (OMPL 1.5 format).
  add_executable(bench_informative_hard bench_informative_hard.cpp)
  target_link_libraries(bench_informative_hard PRIVATE rimp::informative nlohmann_json::nlohmann_json rimp_warnings)
  target_compile_definitions(bench_informative_hard PRIVATE
    RIMP_INFORMATIVE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
endif()
