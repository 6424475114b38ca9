# rimp_viz: pictures of a run in the style of the paper's Figs. 4-6 (map with obstacles, beliefs,
# waypoints, path; det Sigma and |mu_online - mu_offline| over time). Plain types and Cairo; no DDS
# participant (rimp::dds only for the generated types' CDR decoding and the JSON form).
add_library(rimp_viz src/recording.cpp src/render.cpp)
add_library(rimp::viz ALIAS rimp_viz)
target_include_directories(rimp_viz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rimp_viz PUBLIC rimp::scenario rimp::geometry rimp::mcap Eigen3::Eigen PkgConfig::CAIRO
                      PRIVATE rimp::dds nlohmann_json::nlohmann_json rimp_warnings)
