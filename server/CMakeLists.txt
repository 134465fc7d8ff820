# artslam-server: the long-running process; implements api/'s service interface on storage/.
file(GLOB ARTSLAM_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(artslam-server ${ARTSLAM_SERVER_SOURCES})
target_link_libraries(artslam-server PRIVATE artslam_api artslam_storage artslam_core CLI11::CLI11
                      artslam_warnings)
install(TARGETS artslam-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
