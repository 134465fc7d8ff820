# artslam_storage: everything durable (SQLite, or PostgreSQL + PostGIS through libpq). Depends on core, never on HTTP.
find_package(PostgreSQL REQUIRED)
file(GLOB_RECURSE ARTSLAM_STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(artslam_storage STATIC ${ARTSLAM_STORAGE_SOURCES})
artslam_fuzz_coverage("${ARTSLAM_STORAGE_SOURCES}")
target_link_libraries(artslam_storage PUBLIC artslam_core SQLite::SQLite3 PRIVATE PostgreSQL::PostgreSQL artslam_warnings)
