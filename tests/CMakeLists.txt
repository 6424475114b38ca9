# Every folder below tests/ with a CMakeLists.txt is one suite (unit tests per library,
# in-process system tests, process-level tests, benchmarks).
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
