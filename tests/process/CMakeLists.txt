# Process-level tests: the real executables on their own DDS domains, loopback profile.
add_executable(test_process test_sim_process.cpp test_cli_process.cpp test_services_process.cpp)
target_link_libraries(test_process PRIVATE rimp::dds GTest::gtest_main nlohmann_json::nlohmann_json rimp_warnings)
target_compile_definitions(test_process PRIVATE
  RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RIMP_SIM_EXE="$<TARGET_FILE:rimp-sim>"
  RIMP_CLI_EXE="$<TARGET_FILE:rimp>")
add_dependencies(test_process rimp-sim rimp)
# The service processes join the shutdown test and get tests of their own when built.
set(rimp_extra_processes "")
foreach(exe symbolic informative reactive)
  if(TARGET rimp-${exe})
    string(TOUPPER ${exe} upper)
    target_compile_definitions(test_process PRIVATE RIMP_${upper}_EXE="$<TARGET_FILE:rimp-${exe}>")
    add_dependencies(test_process rimp-${exe})
    list(APPEND rimp_extra_processes "\"$<TARGET_FILE:rimp-${exe}>\"")
  endif()
endforeach()
list(JOIN rimp_extra_processes "," rimp_extra_joined)
if(rimp_extra_joined STREQUAL "")
  set(rimp_extra_joined "\"\"")
endif()
target_compile_definitions(test_process PRIVATE "RIMP_EXTRA_PROCESSES=${rimp_extra_joined}")
gtest_discover_tests(test_process DISCOVERY_TIMEOUT 60 PROPERTIES LABELS process TIMEOUT 120)

# The paper's scenarios through deploy/run.sh (all four processes); needs every process.
if(TARGET rimp-symbolic AND TARGET rimp-informative AND TARGET rimp-reactive)
  add_executable(test_scenarios test_scenarios_process.cpp)
  target_link_libraries(test_scenarios PRIVATE rimp::dds GTest::gtest_main nlohmann_json::nlohmann_json rimp_warnings)
  target_compile_definitions(test_scenarios PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RIMP_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(test_scenarios rimp-sim rimp rimp-symbolic rimp-informative rimp-reactive)
  if(RIMP_SANITIZE)
    target_compile_definitions(test_scenarios PRIVATE RIMP_SLOW_BUILD=1)
    set(rimp_scenario_timeout 900)
  else()
    set(rimp_scenario_timeout 180)
  endif()
  gtest_discover_tests(test_scenarios DISCOVERY_TIMEOUT 60 PROPERTIES LABELS scenario TIMEOUT ${rimp_scenario_timeout})
endif()

# Issue 11: each process killed once with SIGKILL mid-run of single_object and respawned by
# deploy/run.sh --respawn (the short variant of deploy/chaos.sh; lockstep).
if(TARGET rimp-symbolic AND TARGET rimp-informative AND TARGET rimp-reactive)
  add_test(NAME chaos_short COMMAND bash -c "rm -rf \"$1\" && \"$0\" --short --out \"$1\""
           ${CMAKE_SOURCE_DIR}/deploy/chaos.sh ${CMAKE_BINARY_DIR}/chaos-short)
  set_tests_properties(chaos_short PROPERTIES LABELS scenario TIMEOUT 1200
                       ENVIRONMENT "RIMP_BUILD_DIR=${CMAKE_BINARY_DIR}")
endif()
