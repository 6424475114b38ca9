# Process-level tests: the real executables on their own DDS domains, loopback profile.
add_executable(test_process test_sim_process.cpp test_cli_process.cpp test_services_process.cpp
                            test_validation_process.cpp)
target_link_libraries(test_process PRIVATE rimp::dds GTest::gtest_main nlohmann_json::nlohmann_json rimp_warnings)
target_compile_definitions(test_process PRIVATE
  RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RIMP_BINARY_DIR="${CMAKE_BINARY_DIR}"
  RIMP_SIM_EXE="$<TARGET_FILE:rimp-sim>"
  RIMP_CLI_EXE="$<TARGET_FILE:rimp>"
  RIMP_CLI_DDS_EXE="$<TARGET_FILE:rimp-dds>")
add_dependencies(test_process rimp-sim rimp rimp-dds)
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

# `rimp bridge` read by Foxglove's WebSocket client (tools/bridge-check; node and its packages
# come from deploy/setup.sh).
find_program(RIMP_NODE node)
if(NOT RIMP_NODE)
  set(RIMP_NODE "")
endif()
add_executable(test_bridge test_bridge_process.cpp)
target_link_libraries(test_bridge PRIVATE rimp::dds GTest::gtest_main nlohmann_json::nlohmann_json rimp_warnings)
target_compile_definitions(test_bridge PRIVATE
  RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RIMP_SIM_EXE="$<TARGET_FILE:rimp-sim>"
  RIMP_CLI_EXE="$<TARGET_FILE:rimp>"
  RIMP_NODE="${RIMP_NODE}"
  RIMP_BRIDGE_CHECK="${CMAKE_SOURCE_DIR}/tools/bridge-check/check.mjs")
add_dependencies(test_bridge rimp-sim rimp)
# Both tests use domain 76 (ctest runs discovered tests in parallel): one lock.
gtest_discover_tests(test_bridge DISCOVERY_TIMEOUT 60 PROPERTIES LABELS process TIMEOUT 120
                     RESOURCE_LOCK rimp_dds_domain_76)

# The secure profile (DDS Security) with the real processes; the run.sh cases need all four.
add_executable(test_security test_security_process.cpp)
target_link_libraries(test_security PRIVATE rimp::dds GTest::gtest_main nlohmann_json::nlohmann_json rimp_warnings)
target_compile_definitions(test_security PRIVATE
  RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RIMP_SIM_EXE="$<TARGET_FILE:rimp-sim>"
  RIMP_CLI_EXE="$<TARGET_FILE:rimp>")
add_dependencies(test_security rimp-sim rimp)
if(TARGET rimp-symbolic)
  target_compile_definitions(test_security PRIVATE RIMP_SYMBOLIC_EXE="$<TARGET_FILE:rimp-symbolic>")
  add_dependencies(test_security rimp-symbolic)
endif()
if(TARGET rimp-symbolic AND TARGET rimp-informative AND TARGET rimp-reactive)
  add_dependencies(test_security rimp-informative rimp-reactive)
  if(RIMP_SANITIZE)
    set(rimp_secure_budget 1700)
  else()
    set(rimp_secure_budget 500)
  endif()
  target_compile_definitions(test_security PRIVATE RIMP_BINARY_DIR="${CMAKE_BINARY_DIR}" RIMP_RUN_BUDGET=${rimp_secure_budget})
  math(EXPR rimp_secure_timeout "${rimp_secure_budget} + 100")
else()
  set(rimp_secure_timeout 300)
endif()
# One label (see tests/viz: gtest_discover_tests flattens a list value, and with "process;security"
# the timeout was never set).
gtest_discover_tests(test_security DISCOVERY_TIMEOUT 60 PROPERTIES LABELS security TIMEOUT ${rimp_secure_timeout})

# Issue 11: each process killed once with SIGKILL mid-run of single_object and respawned by
# deploy/run.sh --respawn (the short variant of deploy/chaos.sh; lockstep).
if(TARGET rimp-symbolic AND TARGET rimp-informative AND TARGET rimp-reactive)
  add_test(NAME chaos_short COMMAND bash -c "rm -rf \"$1\" && \"$0\" --short --out \"$1\""
           ${CMAKE_SOURCE_DIR}/deploy/chaos.sh ${CMAKE_BINARY_DIR}/chaos-short)
  set_tests_properties(chaos_short PROPERTIES LABELS scenario TIMEOUT 1200
                       ENVIRONMENT "RIMP_BUILD_DIR=${CMAKE_BINARY_DIR}")
endif()
