# artslam_server: the services (store-backed api::MapService, worker pool, config, app) as a library, so the
# tests can run the server in-process; artslam-server: the process (main.cpp).
file(GLOB ARTSLAM_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM ARTSLAM_SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(artslam_server STATIC ${ARTSLAM_SERVER_SOURCES})
target_link_libraries(artslam_server PUBLIC artslam_api artslam_storage artslam_core yaml-cpp
                      PRIVATE artslam_warnings)

add_executable(artslam-server main.cpp)
target_link_libraries(artslam-server PRIVATE artslam_server CLI11::CLI11 Threads::Threads artslam_warnings)
install(TARGETS artslam-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
