# Tests of the `rimp` command's parts that run without DDS (the progress line, the validators of
# common/app), and bench_cli.
if(NOT TARGET rimp-dds)
  return()
endif()
add_executable(test_cli_parts test_progress.cpp test_app_cli.cpp ${CMAKE_SOURCE_DIR}/services/cli/src/progress.cpp)
target_include_directories(test_cli_parts PRIVATE ${CMAKE_SOURCE_DIR}/services/cli/src)
target_link_libraries(test_cli_parts PRIVATE rimp::app_cli GTest::gtest_main rimp_warnings)
gtest_discover_tests(test_cli_parts DISCOVERY_TIMEOUT 60)

if(RIMP_BUILD_BENCHMARKS)
  add_executable(bench_cli bench_cli.cpp)
  target_link_libraries(bench_cli PRIVATE rimp_warnings)
  target_compile_definitions(bench_cli PRIVATE RIMP_CLI_EXE="$<TARGET_FILE:rimp>" RIMP_CLI_DDS_EXE="$<TARGET_FILE:rimp-dds>")
  add_dependencies(bench_cli rimp rimp-dds)
endif()
