# rimp: the command for people, as two executables from one set of subcommands (src/commands.hpp):
# - `rimp` links no DDS library: it runs the subcommands below that need none (ltl2ba, task,
#   scenario, render, run, batch, generate) and execs its sibling for every other word, so a translation
#   costs no Fast DDS loading (issue 14: under 5 ms per `rimp ltl2ba` call);
# - `rimp-dds` has every subcommand; users call `rimp`, which hands over to it.
set(rimp_cli_front_sources src/scenario.cpp src/batch.cpp src/generate.cpp)
set(rimp_cli_front_libraries rimp::scenario rimp::worldgen rimp::app_cli)
if(TARGET rimp_symbolic)
  list(APPEND rimp_cli_front_sources src/ltl2ba.cpp src/task.cpp)
  list(APPEND rimp_cli_front_libraries rimp::symbolic)
else()
  list(APPEND rimp_cli_front_sources src/ltl2ba_stub.cpp src/task_stub.cpp)
endif()
if(TARGET rimp_viz)
  list(APPEND rimp_cli_front_sources src/render.cpp)
  list(APPEND rimp_cli_front_libraries rimp::viz)
else()
  list(APPEND rimp_cli_front_sources src/render_stub.cpp)
endif()

# The subcommands that talk DDS (rimp-dds only).
set(rimp_cli_dds_sources src/topics.cpp src/echo.cpp src/pub.cpp src/monitor.cpp src/progress.cpp)
set(rimp_cli_dds_libraries rimp::dds)
if(TARGET rimp_mcap)
  list(APPEND rimp_cli_dds_sources src/record.cpp)
  list(APPEND rimp_cli_dds_libraries rimp::mcap)
else()
  list(APPEND rimp_cli_dds_sources src/record_stub.cpp)
endif()

# Compiled once, linked into both.
add_library(rimp_cli_front OBJECT ${rimp_cli_front_sources})
target_link_libraries(rimp_cli_front PUBLIC ${rimp_cli_front_libraries} PRIVATE rimp_warnings)
target_compile_definitions(rimp_cli_front PRIVATE RIMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(rimp src/main.cpp)
target_compile_definitions(rimp PRIVATE RIMP_CLI_FRONT=1)
target_link_libraries(rimp PRIVATE rimp_cli_front rimp_warnings)

add_executable(rimp-dds src/main.cpp ${rimp_cli_dds_sources})
target_link_libraries(rimp-dds PRIVATE rimp_cli_front ${rimp_cli_dds_libraries} rimp_warnings)
# `rimp` execs rimp-dds: building one builds both.
add_dependencies(rimp rimp-dds)
