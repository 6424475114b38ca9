add_executable(test_dds test_dds.cpp test_security_files.cpp)
target_link_libraries(test_dds PRIVATE rimp::dds GTest::gtest_main rimp_warnings)
target_compile_definitions(test_dds PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Each test process uses its own domain (213 + an offset per test, see settingsFor in test_dds.cpp).
gtest_discover_tests(test_dds DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds)

add_executable(test_validate test_validate.cpp)
target_link_libraries(test_validate PRIVATE rimp::dds GTest::gtest_main rimp_warnings)
gtest_discover_tests(test_validate DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds)

if(RIMP_FUZZ)
  # One libFuzzer target per message type (CDR bytes -> deserialize -> validate -> JSON), and the
  # tool that writes their seed corpora from real messages (deploy/fuzz.sh runs both).
  foreach(message RobotState VelocityCommand GripperCommand GripperResult LaserScan ObjectMeasurements
                  ObstacleDetections SimClock SensorBundle SymbolicAction ActionResult TaskStatus PlanRequest
                  WaypointBundle ObjectBelief MapUpdate NodeStatus)
    add_executable(fuzz_msg_${message} fuzz_message.cpp)
    target_compile_definitions(fuzz_msg_${message} PRIVATE RIMP_FUZZ_MESSAGE=${message})
    target_compile_options(fuzz_msg_${message} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_msg_${message} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_msg_${message} PRIVATE rimp::dds rimp_warnings)
  endforeach()
  add_executable(fuzz_seeds fuzz_seeds.cpp)
  target_compile_definitions(fuzz_seeds PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # A plain program, but the libraries it links carry the fuzzers' coverage hooks: their
  # runtime without libFuzzer's main.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libclang_rt.fuzzer_no_main-x86_64.a
                  OUTPUT_VARIABLE rimp_fuzzer_no_main OUTPUT_STRIP_TRAILING_WHITESPACE)
  target_link_libraries(fuzz_seeds PRIVATE rimp::dds rimp::scenario rimp::sim rimp::sim_msg ${rimp_fuzzer_no_main} rimp_warnings)
endif()

if(RIMP_BUILD_BENCHMARKS)
  # Two processes (the binary starts itself again with --pong); prints figures, asserts nothing.
  add_executable(bench_dds bench_dds.cpp)
  target_link_libraries(bench_dds PRIVATE rimp::dds rimp_warnings)
  target_compile_definitions(bench_dds PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
