# rimp: reactive informative planning for mobile manipulation under uncertainty.
# One build for every library, process, test and benchmark.
cmake_minimum_required(VERSION 3.22)
project(rimp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RIMP_BUILD_TESTS "Build the test suite" ON)
option(RIMP_BUILD_BENCHMARKS "Build the benchmarks" OFF)
option(RIMP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RIMP_SANITIZE_THREAD "Build with ThreadSanitizer (not with RIMP_SANITIZE; Fast DDS itself is not instrumented, so races inside it go unseen)" OFF)
option(RIMP_FUZZ "Build libFuzzer targets (needs clang)" OFF)

# Warnings for our own code only (generated IDL code gets none of these).
add_library(rimp_warnings INTERFACE)
target_compile_options(rimp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

if(RIMP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(RIMP_SANITIZE_THREAD)
  if(RIMP_SANITIZE)
    message(FATAL_ERROR "RIMP_SANITIZE_THREAD and RIMP_SANITIZE cannot be combined (ThreadSanitizer excludes AddressSanitizer)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fcl REQUIRED)
find_package(ompl REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem system serialization program_options)
find_package(CLI11 2.1 CONFIG REQUIRED)  # every executable's command line (common/app)

# OMPL 1.5's config exports variables, not targets: wrap them once.
add_library(rimp_ompl INTERFACE)
target_include_directories(rimp_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(rimp_ompl INTERFACE ${OMPL_LIBRARIES} Boost::filesystem Boost::system Boost::serialization)

# Each area adds itself when present (libraries first, then processes, then tests).
# RIMP_EXCLUDE skips areas by folder name (e.g. -DRIMP_EXCLUDE="reactive;sim") for partial builds.
set(RIMP_EXCLUDE "" CACHE STRING "Areas (folder names) to leave out of the build")
function(rimp_add_subdirs parent)
  foreach(sub ${ARGN})
    if(sub IN_LIST RIMP_EXCLUDE)
      continue()
    endif()
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${parent}/${sub}/CMakeLists.txt)
      add_subdirectory(${parent}/${sub})
    endif()
  endforeach()
endfunction()


rimp_add_subdirs(common app geometry scenario worldgen estimation plan logging mcap)
rimp_add_subdirs(. idl)
rimp_add_subdirs(common dds)
rimp_add_subdirs(. sim)
rimp_add_subdirs(services symbolic informative reactive reactive/execution viz cli symbolic/app informative/app reactive/app)

if(RIMP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
