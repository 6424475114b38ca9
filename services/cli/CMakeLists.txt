# rimp: the command for people, as two executables from one set of subcommands (src/commands.hpp):
# - `rimp` links no DDS library (nor Cairo): it runs the light subcommands itself (ltl2ba, task,
#   scenario, run, batch, generate) and execs its sibling for every other word, so a translation
#   costs no Fast DDS or X11 loading (issue 14: under 5 ms per `rimp ltl2ba` call; bench_cli
#   measures it);
# - `rimp-dds` has every subcommand (the DDS ones and render); users call `rimp`, which hands
#   over to it.
set(rimp_cli_front_sources src/scenario.cpp src/batch.cpp src/generate.cpp)
set(rimp_cli_front_libraries rimp::scenario rimp::worldgen rimp::app_cli)
if(TARGET rimp_symbolic)
  list(APPEND rimp_cli_front_sources src/ltl2ba.cpp src/task.cpp)
  list(APPEND rimp_cli_front_libraries rimp::symbolic)
else()
  list(APPEND rimp_cli_front_sources src/ltl2ba_stub.cpp src/task_stub.cpp)
endif()

# The subcommands that talk DDS or draw (rimp-dds only).
set(rimp_cli_dds_sources src/topics.cpp src/echo.cpp src/pub.cpp src/monitor.cpp src/progress.cpp)
set(rimp_cli_dds_libraries rimp::dds)
if(TARGET rimp_mcap)
  list(APPEND rimp_cli_dds_sources src/record.cpp)
  list(APPEND rimp_cli_dds_libraries rimp::mcap)
else()
  list(APPEND rimp_cli_dds_sources src/record_stub.cpp)
endif()
# `rimp render` decodes CDR recordings with the generated types (rimp_viz links rimp::dds), so it
# lives on the DDS side too.
if(TARGET rimp_viz)
  list(APPEND rimp_cli_dds_sources src/render.cpp)
  list(APPEND rimp_cli_dds_libraries rimp::viz)
else()
  list(APPEND rimp_cli_dds_sources src/render_stub.cpp)
endif()
# `rimp bridge` (the Foxglove WebSocket protocol) needs websocketpp with Boost.Asio (Debian
# libwebsocketpp-dev, libboost-dev) and the scenario library; its scene channel's schema comes
# from the pinned @foxglove/schemas in tools/bridge-check (deploy/setup.sh installs it).
find_path(RIMP_WEBSOCKETPP_INCLUDE websocketpp/server.hpp)
find_package(Boost QUIET)
find_package(Threads REQUIRED)
set(rimp_cli_bridge OFF)
if(RIMP_WEBSOCKETPP_INCLUDE AND Boost_FOUND)
  set(rimp_cli_bridge ON)
  list(APPEND rimp_cli_dds_sources src/bridge.cpp)
  set(rimp_scene_schemas ${CMAKE_SOURCE_DIR}/tools/bridge-check/node_modules/@foxglove/schemas)
  find_program(RIMP_NODE_FOR_SCHEMA node)
  if(RIMP_NODE_FOR_SCHEMA AND EXISTS ${rimp_scene_schemas}/package.json)
    add_custom_command(
      OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/scene_schema.cpp
      COMMAND ${RIMP_NODE_FOR_SCHEMA} ${CMAKE_SOURCE_DIR}/tools/bridge-check/scene-schema.mjs ${CMAKE_CURRENT_BINARY_DIR}/scene_schema.cpp
      DEPENDS ${CMAKE_SOURCE_DIR}/tools/bridge-check/scene-schema.mjs ${rimp_scene_schemas}/package.json
      COMMENT "Foxglove's SceneUpdate JSON schema for rimp bridge"
      VERBATIM)
    list(APPEND rimp_cli_dds_sources ${CMAKE_CURRENT_BINARY_DIR}/scene_schema.cpp)
  else()
    message(WARNING "rimp bridge: no ${rimp_scene_schemas} (run deploy/setup.sh): the scene channel gets a minimal schema")
    list(APPEND rimp_cli_dds_sources src/scene_schema_fallback.cpp)
  endif()
else()
  message(WARNING "rimp bridge: websocketpp or Boost not found (install libwebsocketpp-dev libboost-dev): the bridge is left out")
  list(APPEND rimp_cli_dds_sources src/bridge_stub.cpp)
endif()

# Compiled once, linked into both.
add_library(rimp_cli_front OBJECT ${rimp_cli_front_sources})
target_link_libraries(rimp_cli_front PUBLIC ${rimp_cli_front_libraries} PRIVATE rimp_warnings)
target_compile_definitions(rimp_cli_front PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The front is linked statically where it can be (not with sanitizers or fuzzing, only with a static
# yaml-cpp): with no work for the dynamic loader, a call costs little more than the exec itself
# (measured on the 2-core machine under load: 3.2 ms of CPU static, 7.2 ms dynamic, 1.9 ms for
# /bin/true). Its objects and archives are named directly so that no shared library comes in
# through the targets' link interfaces.
find_library(RIMP_YAML_CPP_STATIC NAMES libyaml-cpp.a)
mark_as_advanced(RIMP_YAML_CPP_STATIC)
if(NOT RIMP_SANITIZE AND NOT RIMP_FUZZ AND RIMP_YAML_CPP_STATIC AND TARGET rimp_symbolic)
  add_executable(rimp src/main.cpp $<TARGET_OBJECTS:rimp_cli_front>)
  target_link_libraries(rimp PRIVATE rimp::app_cli rimp_warnings
                        $<TARGET_FILE:rimp_worldgen> $<TARGET_FILE:rimp_scenario> $<TARGET_FILE:rimp_symbolic> $<TARGET_FILE:rimp_geometry>
                        ${RIMP_YAML_CPP_STATIC})
  add_dependencies(rimp rimp_cli_front rimp_worldgen rimp_scenario rimp_symbolic rimp_geometry)
  target_link_options(rimp PRIVATE -static)
else()
  add_executable(rimp src/main.cpp)
  target_link_libraries(rimp PRIVATE rimp_cli_front rimp_warnings)
endif()
target_compile_definitions(rimp PRIVATE RIMP_CLI_FRONT=1)

add_executable(rimp-dds src/main.cpp ${rimp_cli_dds_sources})
target_link_libraries(rimp-dds PRIVATE rimp_cli_front ${rimp_cli_dds_libraries} rimp_warnings)
target_compile_definitions(rimp-dds PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(rimp_cli_bridge)
  target_include_directories(rimp-dds SYSTEM PRIVATE ${RIMP_WEBSOCKETPP_INCLUDE} ${Boost_INCLUDE_DIRS})
  target_include_directories(rimp-dds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(rimp-dds PRIVATE rimp::scenario Threads::Threads)
endif()
# `rimp` execs rimp-dds: building one builds both.
add_dependencies(rimp rimp-dds)
