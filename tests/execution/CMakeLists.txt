# Unit tests of the executor's parts, each alone (services/reactive/execution): belief tracker,
# sensed map, progress checker, replan monitor, guides, behaviours, parameters.
if(TARGET rimp_reactive_execution)
  add_executable(test_execution
    test_parts.cpp
    test_behaviours.cpp
    test_executor_params.cpp
    test_safe_drives.cpp
    test_restart.cpp
    test_worlds.cpp)
  target_link_libraries(test_execution PRIVATE rimp::reactive_execution rimp::scenario GTest::gtest_main
                        spdlog::spdlog rimp_warnings)
  target_compile_definitions(test_execution PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(test_execution DISCOVERY_TIMEOUT 60)
endif()
