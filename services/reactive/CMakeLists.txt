# Reactive controller library (reactive.md): local free space, the purging diffeomorphism h,
# the control step. No DDS here; main.cpp (the process) wires DDS to ReactiveController.
add_library(rimp_reactive
  src/local_free_space.cpp
  src/polygon_preprocessing.cpp
  src/convex_decomposition.cpp
  src/diffeomorphism.cpp
  src/controller.cpp)
add_library(rimp::reactive ALIAS rimp_reactive)
target_include_directories(rimp_reactive PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/common/scenario/include)
target_link_libraries(rimp_reactive PUBLIC rimp::geometry Eigen3::Eigen PRIVATE Boost::boost rimp_warnings)
# Boost.Geometry's buffer templates trip GCC's maybe-uninitialized analysis (not our code).
set_source_files_properties(src/polygon_preprocessing.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
