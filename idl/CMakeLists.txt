# The message contract. Types are generated at build time with fastddsgen (-typeros2 -cs:
# ROS 2 type names rimp::msg::dds_::Name_) into the build tree, never committed, and built
# once into rimp_msgs, which every process links.
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(rimp_idl_names Common Robot Sensors Task Plan)
set(rimp_idl_out ${CMAKE_CURRENT_BINARY_DIR}/gen/rimp/msg)
set(rimp_idl_files)
set(rimp_idl_sources)
foreach(name ${rimp_idl_names})
  list(APPEND rimp_idl_files ${CMAKE_CURRENT_SOURCE_DIR}/rimp/msg/${name}.idl)
  list(APPEND rimp_idl_sources ${rimp_idl_out}/${name}.cxx ${rimp_idl_out}/${name}PubSubTypes.cxx)
endforeach()

add_custom_command(
  OUTPUT ${rimp_idl_sources}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${rimp_idl_out}
  COMMAND ${FASTDDSGEN} -typeros2 -cs -replace -d ${rimp_idl_out} -I ${CMAKE_CURRENT_SOURCE_DIR} ${rimp_idl_files}
  DEPENDS ${rimp_idl_files}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Generating rimp message types with fastddsgen"
  VERBATIM)

# The same IDL as text (omgidl schemas of recordings and of the Foxglove bridge), regenerated
# whenever a file changes, so it can never drift from the types.
add_custom_command(
  OUTPUT ${rimp_idl_out}/idl_text.cpp
  COMMAND ${CMAKE_COMMAND} -DIDL_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${rimp_idl_out}/idl_text.cpp
          "-DNAMES=${rimp_idl_names}" -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  DEPENDS ${rimp_idl_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  COMMENT "Embedding the rimp IDL text"
  VERBATIM)

add_library(rimp_msgs ${rimp_idl_sources} ${rimp_idl_out}/idl_text.cpp)
add_library(rimp::msgs ALIAS rimp_msgs)
# Generated headers include each other as "Common.h", so both levels are on the path.
target_include_directories(rimp_msgs SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen ${rimp_idl_out})
target_include_directories(rimp_msgs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rimp_msgs PUBLIC fastrtps fastcdr)

if(RIMP_FUZZ)
  # Coverage feedback for tests/dds/fuzz_msg_* comes from the generated deserialize code too.
  target_compile_options(rimp_msgs PRIVATE -fsanitize=fuzzer-no-link)
endif()
