add_executable(test_viz test_viz.cpp)
target_link_libraries(test_viz PRIVATE rimp::viz rimp::mcap nlohmann_json::nlohmann_json GTest::gtest_main rimp_warnings)
target_compile_definitions(test_viz PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(TARGET rimp)
  # The command-line behaviour (exit 2 on a missing recording) is tested on the real binary.
  target_compile_definitions(test_viz PRIVATE RIMP_CLI="$<TARGET_FILE:rimp>")
  add_dependencies(test_viz rimp)
endif()
gtest_discover_tests(test_viz DISCOVERY_TIMEOUT 60 PROPERTIES LABELS viz)
