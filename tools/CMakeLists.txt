# artslam: the command-line tool (info, and later run, sim, eval, upload, export, bench).
file(GLOB ARTSLAM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(artslam ${ARTSLAM_CLI_SOURCES})
target_link_libraries(artslam PRIVATE artslam_api artslam_storage artslam_core CLI11::CLI11
                      nlohmann_json::nlohmann_json artslam_warnings)
install(TARGETS artslam RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
