add_executable(test_viz test_viz.cpp)
target_link_libraries(test_viz PRIVATE rimp::viz rimp::dds rimp::mcap nlohmann_json::nlohmann_json GTest::gtest_main rimp_warnings)
target_compile_definitions(test_viz PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(TARGET rimp)
  # The command-line behaviour (exit 2 on a missing recording) is tested on the real binary.
  target_compile_definitions(test_viz PRIVATE RIMP_CLI="$<TARGET_FILE:rimp>")
  add_dependencies(test_viz rimp)
endif()
gtest_discover_tests(test_viz DISCOVERY_TIMEOUT 60 PROPERTIES LABELS viz)

# `rimp record` as a process on its own DDS domain (71), fed by the test's own participant.
if(TARGET rimp)
  add_executable(test_record test_record.cpp)
  target_link_libraries(test_record PRIVATE rimp::dds rimp::mcap nlohmann_json::nlohmann_json GTest::gtest_main rimp_warnings)
  target_include_directories(test_record PRIVATE ${CMAKE_SOURCE_DIR}/tests/process)
  # The recorded file is also read by tools/mcap-check (node; deploy/setup.sh installs it).
  find_program(RIMP_NODE node)
  if(NOT RIMP_NODE)
    set(RIMP_NODE "")
  endif()
  target_compile_definitions(test_record PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RIMP_CLI_EXE="$<TARGET_FILE:rimp>"
                             RIMP_NODE="${RIMP_NODE}" RIMP_MCAP_CHECK="${CMAKE_SOURCE_DIR}/tools/mcap-check/check.mjs")
  add_dependencies(test_record rimp)
  # Both tests record domain 71: ctest runs discovered tests in parallel, and two recorders on one
  # domain each see the other's five clocks, so they hold one lock. One label: CMake 3.25's
  # gtest_discover_tests flattens a list value ("viz;process" became LABELS viz, a property named
  # process set to TIMEOUT, and so on: no timeout and no lock were set).
  gtest_discover_tests(test_record DISCOVERY_TIMEOUT 60 PROPERTIES LABELS viz TIMEOUT 60
                       RESOURCE_LOCK rimp_dds_domain_71)
endif()

# Peak memory of `rimp render` on a long (6000 s) CDR recording, against the 100 MB target.
if(RIMP_BUILD_BENCHMARKS AND TARGET rimp)
  add_executable(bench_render_memory bench_render_memory.cpp)
  target_link_libraries(bench_render_memory PRIVATE rimp::dds rimp::mcap rimp_warnings)
  target_compile_definitions(bench_render_memory PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RIMP_CLI_EXE="$<TARGET_FILE:rimp>")
  add_dependencies(bench_render_memory rimp)
endif()
