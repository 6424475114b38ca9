# Process-level tests: the real executables on their own DDS domains, loopback profile.
add_executable(test_process test_sim_process.cpp test_cli_process.cpp)
target_link_libraries(test_process PRIVATE rimp::dds GTest::gtest_main nlohmann_json::nlohmann_json rimp_warnings)
set(rimp_extra_processes "\"\"")
target_compile_definitions(test_process PRIVATE
  RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RIMP_SIM_EXE="$<TARGET_FILE:rimp-sim>"
  RIMP_CLI_EXE="$<TARGET_FILE:rimp>"
  RIMP_EXTRA_PROCESSES=${rimp_extra_processes})
add_dependencies(test_process rimp-sim rimp)
gtest_discover_tests(test_process DISCOVERY_TIMEOUT 60 PROPERTIES LABELS process TIMEOUT 120)
