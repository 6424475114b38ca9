add_library(rimp_scenario src/loader.cpp src/scenario.cpp src/executor_settings.cpp)
add_library(rimp::scenario ALIAS rimp_scenario)
target_include_directories(rimp_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rimp_scenario PUBLIC rimp::geometry Eigen3::Eigen PRIVATE yaml-cpp rimp_warnings)

if(RIMP_FUZZ)
  # Coverage feedback for tests/scenario/fuzz_scenario comes from inside the loader.
  target_compile_options(rimp_scenario PRIVATE -fsanitize=fuzzer-no-link)
endif()
