# In-process system tests: the libraries of every process wired together in lockstep.
if(TARGET rimp_reactive_execution AND TARGET rimp_sim AND TARGET rimp_informative AND TARGET rimp_scenario)
  add_executable(test_system test_closed_loop.cpp test_executor.cpp test_fix_mode.cpp)
  target_link_libraries(test_system PRIVATE rimp::reactive_execution rimp::sim rimp::informative rimp::scenario
                        GTest::gtest_main spdlog::spdlog rimp_warnings)
  target_compile_definitions(test_system PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(test_system DISCOVERY_TIMEOUT 60 PROPERTIES LABELS system TIMEOUT 300)
  # The whole task with the symbolic controller choosing the actions.
  if(TARGET rimp_symbolic)
    add_executable(test_system_task test_task.cpp)
    target_link_libraries(test_system_task PRIVATE rimp::reactive_execution rimp::sim rimp::informative
                          rimp::scenario rimp::symbolic GTest::gtest_main spdlog::spdlog rimp_warnings)
    target_compile_definitions(test_system_task PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    gtest_discover_tests(test_system_task DISCOVERY_TIMEOUT 60 PROPERTIES LABELS system TIMEOUT 300)
    # Generated worlds (rimp::worldgen) through the whole task.
    if(TARGET rimp_worldgen)
      add_executable(test_system_generated test_generated.cpp)
      target_link_libraries(test_system_generated PRIVATE rimp::reactive_execution rimp::sim rimp::informative
                            rimp::scenario rimp::symbolic rimp::worldgen GTest::gtest_main spdlog::spdlog rimp_warnings)
      gtest_discover_tests(test_system_generated DISCOVERY_TIMEOUT 60 PROPERTIES LABELS system TIMEOUT 600)
    endif()
  endif()
endif()
