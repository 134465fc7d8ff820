# artslam_api: the wire contract (types, JSON codecs, routes, client). Uses core types only.
file(GLOB_RECURSE ARTSLAM_API_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(artslam_api STATIC ${ARTSLAM_API_SOURCES})
artslam_fuzz_coverage("${ARTSLAM_API_SOURCES}")
target_link_libraries(artslam_api PUBLIC artslam_core nlohmann_json::nlohmann_json PkgConfig::HTTPLIB PkgConfig::COMPRESSION
                      PRIVATE PkgConfig::MHD artslam_warnings)
