# rimp: the command for people.
set(rimp_cli_sources src/main.cpp src/parse.cpp src/topics.cpp src/echo.cpp src/pub.cpp src/scenario.cpp src/monitor.cpp src/batch.cpp)
set(rimp_cli_libraries rimp::dds rimp::scenario rimp_warnings)
if(TARGET rimp_symbolic)
  list(APPEND rimp_cli_sources src/ltl2ba.cpp src/task.cpp)
  list(APPEND rimp_cli_libraries rimp::symbolic)
else()
  list(APPEND rimp_cli_sources src/ltl2ba_stub.cpp src/task_stub.cpp)
endif()
# `rimp record` needs common/mcap; `rimp render` needs services/viz, which the top-level list
# adds after this folder, so its target does not exist yet: decide as rimp_add_subdirs will.
if(TARGET rimp_mcap)
  list(APPEND rimp_cli_sources src/record.cpp)
  list(APPEND rimp_cli_libraries rimp::mcap)
else()
  list(APPEND rimp_cli_sources src/record_stub.cpp)
endif()
if(TARGET rimp_mcap AND NOT "viz" IN_LIST RIMP_EXCLUDE AND EXISTS ${CMAKE_SOURCE_DIR}/services/viz/CMakeLists.txt)
  list(APPEND rimp_cli_sources src/render.cpp)
  list(APPEND rimp_cli_libraries rimp::viz)
else()
  list(APPEND rimp_cli_sources src/render_stub.cpp)
endif()
# `rimp bridge` (the Foxglove WebSocket protocol) needs websocketpp with Boost.Asio (Debian
# libwebsocketpp-dev, libboost-dev) and the scenario library; its scene channel's schema comes
# from the pinned @foxglove/schemas in tools/bridge-check (deploy/setup.sh installs it).
find_path(RIMP_WEBSOCKETPP_INCLUDE websocketpp/server.hpp)
find_package(Boost QUIET)
find_package(Threads REQUIRED)
if(RIMP_WEBSOCKETPP_INCLUDE AND Boost_FOUND)
  list(APPEND rimp_cli_sources src/bridge.cpp)
  set(rimp_scene_schemas ${CMAKE_SOURCE_DIR}/tools/bridge-check/node_modules/@foxglove/schemas)
  find_program(RIMP_NODE_FOR_SCHEMA node)
  if(RIMP_NODE_FOR_SCHEMA AND EXISTS ${rimp_scene_schemas}/package.json)
    add_custom_command(
      OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/scene_schema.cpp
      COMMAND ${RIMP_NODE_FOR_SCHEMA} ${CMAKE_SOURCE_DIR}/tools/bridge-check/scene-schema.mjs ${CMAKE_CURRENT_BINARY_DIR}/scene_schema.cpp
      DEPENDS ${CMAKE_SOURCE_DIR}/tools/bridge-check/scene-schema.mjs ${rimp_scene_schemas}/package.json
      COMMENT "Foxglove's SceneUpdate JSON schema for rimp bridge"
      VERBATIM)
    list(APPEND rimp_cli_sources ${CMAKE_CURRENT_BINARY_DIR}/scene_schema.cpp)
  else()
    message(WARNING "rimp bridge: no ${rimp_scene_schemas} (run deploy/setup.sh): the scene channel gets a minimal schema")
    list(APPEND rimp_cli_sources src/scene_schema_fallback.cpp)
  endif()
else()
  message(WARNING "rimp bridge: websocketpp or Boost not found (install libwebsocketpp-dev libboost-dev): the bridge is left out")
  list(APPEND rimp_cli_sources src/bridge_stub.cpp)
endif()
add_executable(rimp ${rimp_cli_sources})
if(RIMP_WEBSOCKETPP_INCLUDE AND Boost_FOUND)
  target_include_directories(rimp SYSTEM PRIVATE ${RIMP_WEBSOCKETPP_INCLUDE} ${Boost_INCLUDE_DIRS})
  target_include_directories(rimp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(rimp PRIVATE Threads::Threads)
endif()
target_link_libraries(rimp PRIVATE ${rimp_cli_libraries})
target_compile_definitions(rimp PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
