# Reactive controller tests (reactive.md). The golden data (copied from the project's shared
# reference data, so a fresh clone tests on its own) is in tests/reactive/data, passed in as
# RIMP_SHARED_DATA (override with -DRIMP_SHARED_DATA=...).
set(RIMP_SHARED_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data" CACHE PATH "Folder with the golden data")

add_library(rimp_reactive_test_support STATIC support/kinematic_world.cpp support/random_worlds.cpp)
target_include_directories(rimp_reactive_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(rimp_reactive_test_support PUBLIC rimp::reactive PRIVATE rimp_warnings)

add_executable(test_reactive
  test_local_free_space.cpp
  test_diffeomorphism.cpp
  test_controller.cpp
  test_closed_loop.cpp)
find_package(Threads REQUIRED)
target_link_libraries(test_reactive PRIVATE rimp_reactive_test_support rimp::reactive
  nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads rimp_warnings)
target_compile_definitions(test_reactive PRIVATE RIMP_SHARED_DATA="${RIMP_SHARED_DATA}")
gtest_discover_tests(test_reactive DISCOVERY_TIMEOUT 60)

# 100 random closed-loop worlds: labelled "long" (ctest -L long); skipped in the fast suite.
add_test(NAME reactive_closed_loop_100_worlds
  COMMAND test_reactive --gtest_filter=ClosedLoopRandomWorldsLong.*)
# About 5 s in Release; Debug with sanitizers runs it about 150x slower (some 800 s).
if(RIMP_SANITIZE)
  set(rimp_long_timeout 2400)
else()
  set(rimp_long_timeout 600)
endif()
set_tests_properties(reactive_closed_loop_100_worlds PROPERTIES
  ENVIRONMENT RIMP_LONG_TESTS=1 LABELS long TIMEOUT ${rimp_long_timeout})

if(RIMP_BUILD_BENCHMARKS)
  add_executable(bench_reactive bench_reactive.cpp)
  target_link_libraries(bench_reactive PRIVATE rimp_reactive_test_support rimp::reactive rimp_warnings)
endif()

# rimp-reactive's --timing file across a respawn (services/reactive/app/timing.cpp).
if(TARGET rimp-reactive)
  add_executable(test_reactive_timing test_timing.cpp ${CMAKE_SOURCE_DIR}/services/reactive/app/timing.cpp)
  target_include_directories(test_reactive_timing PRIVATE ${CMAKE_SOURCE_DIR}/services/reactive/app)
  target_link_libraries(test_reactive_timing PRIVATE rimp::dds nlohmann_json::nlohmann_json GTest::gtest_main rimp_warnings)
  gtest_discover_tests(test_reactive_timing DISCOVERY_TIMEOUT 60)
endif()
