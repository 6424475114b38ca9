# rimp_app_cli: what every rimp executable's command line shares (CLI11, header only): --help and
# --version on each, one clear line and exit 2 for anything malformed, strict number validators.
# The project version comes from project(VERSION) through a generated header, so every executable
# prints the same string.
configure_file(version.hpp.in ${CMAKE_BINARY_DIR}/generated/rimp/version.hpp @ONLY)
add_library(rimp_app_cli INTERFACE)
add_library(rimp::app_cli ALIAS rimp_app_cli)
target_include_directories(rimp_app_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(rimp_app_cli INTERFACE CLI11::CLI11)
