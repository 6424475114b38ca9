add_executable(test_mcap test_mcap.cpp)
target_link_libraries(test_mcap PRIVATE rimp::mcap GTest::gtest_main rimp_warnings)
gtest_discover_tests(test_mcap DISCOVERY_TIMEOUT 60 PROPERTIES LABELS mcap)

# The same files read by Foxglove's @mcap/core (tools/mcap-check, installed by deploy/setup.sh).
# Without node the test still builds and then fails, saying what is missing.
find_program(RIMP_NODE node)
if(NOT RIMP_NODE)
  set(RIMP_NODE "")
endif()
add_executable(test_mcap_check test_mcap_check.cpp)
target_link_libraries(test_mcap_check PRIVATE rimp::mcap nlohmann_json::nlohmann_json GTest::gtest_main rimp_warnings)
target_compile_definitions(test_mcap_check PRIVATE RIMP_NODE="${RIMP_NODE}"
                           RIMP_MCAP_CHECK="${CMAKE_SOURCE_DIR}/tools/mcap-check/check.mjs")
gtest_discover_tests(test_mcap_check DISCOVERY_TIMEOUT 60 PROPERTIES LABELS mcap)
