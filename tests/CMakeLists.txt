# Every folder below tests/ with a CMakeLists.txt is one suite (unit tests per library,
# in-process system tests, process-level tests, benchmarks).
#
# DDS domains: ctest runs tests in parallel (deploy/test.sh: -j 2), so a test's participants need
# a domain no test that may run beside it uses. Fixed domains: process tests 31-55, 71 (record),
# 76 (bridge), 151-198 (security, sim, services, validation); test_dds 213-225; bench_dds 210.
# deploy/run.sh (and every test through it or batch.sh) takes a free one of 100-149 and holds its
# lock. Tests of one executable that share a domain hold a RESOURCE_LOCK; with
# gtest_discover_tests give each property a single value (CMake 3.25 flattens a list there, and
# the pairs after it shift).
file(GLOB rimp_test_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT rimp_test_dirs)
foreach(dir ${rimp_test_dirs})
  if(dir IN_LIST RIMP_EXCLUDE)
    continue()
  endif()
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
