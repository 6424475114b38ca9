find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(rimp_dds src/node.cpp src/convert.cpp src/json.cpp src/security.cpp src/validate.cpp)
add_library(rimp::dds ALIAS rimp_dds)
target_include_directories(rimp_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(rimp_dds PRIVATE RIMP_DEFAULT_DDS_DIR="${CMAKE_SOURCE_DIR}/deploy/dds")
# OpenSSL checks the secure profile's files before Fast DDS does (security.cpp).
target_link_libraries(rimp_dds PUBLIC rimp::msgs rimp::geometry Eigen3::Eigen spdlog::spdlog nlohmann_json::nlohmann_json
                      PRIVATE OpenSSL::Crypto rimp_warnings)

if(RIMP_FUZZ)
  # Coverage feedback for tests/dds/fuzz_msg_* comes from validate() and the JSON conversion.
  target_compile_options(rimp_dds PRIVATE -fsanitize=fuzzer-no-link)
endif()
