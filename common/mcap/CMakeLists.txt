# rimp_mcap: our own writer and reader of the MCAP container format (https://mcap.dev/spec),
# used by `rimp record` and `rimp render`. No DDS, no third-party MCAP code.
add_library(rimp_mcap src/mcap.cpp)
add_library(rimp::mcap ALIAS rimp_mcap)
target_include_directories(rimp_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rimp_mcap PRIVATE rimp_warnings)
