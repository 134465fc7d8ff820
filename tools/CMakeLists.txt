# artslam_sim: the drive simulator (a library: the CLI and the tests use it).
file(GLOB ARTSLAM_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
add_library(artslam_sim STATIC ${ARTSLAM_SIM_SOURCES})
target_link_libraries(artslam_sim PUBLIC artslam_core PRIVATE artslam_warnings TBB::tbb)

# artslam: the command-line tool.
file(GLOB ARTSLAM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(artslam ${ARTSLAM_CLI_SOURCES})
target_link_libraries(artslam PRIVATE artslam_sim artslam_api artslam_storage artslam_core CLI11::CLI11
                      nlohmann_json::nlohmann_json artslam_warnings)
install(TARGETS artslam RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
