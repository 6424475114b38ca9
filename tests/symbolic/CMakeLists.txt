add_executable(test_symbolic
  test_parser.cpp
  test_translator.cpp
  test_families.cpp
  test_controller.cpp
  test_spin.cpp
  test_cli.cpp
)
target_link_libraries(test_symbolic PRIVATE rimp::symbolic GTest::gtest_main rimp_warnings)
target_compile_definitions(test_symbolic PRIVATE RIMP_SPIN_PATH="/usr/bin/spin")
gtest_discover_tests(test_symbolic DISCOVERY_TIMEOUT 60)

if(RIMP_BUILD_BENCHMARKS)
  add_executable(bench_ltl2ba bench_ltl2ba.cpp)
  target_link_libraries(bench_ltl2ba PRIVATE rimp::symbolic rimp_warnings)
endif()

if(RIMP_FUZZ)
  add_executable(fuzz_ltl fuzz_ltl.cpp)
  target_compile_options(fuzz_ltl PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_ltl PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_ltl PRIVATE rimp::symbolic rimp_warnings)
endif()
