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

# --- The web viewer (server/web/: three.js from npm, bundled by esbuild) -------------------------
# Built into <build>/web, installed in share/artslam/web; artslam-server finds the installed copy
# beside its executable, else this build's (server/web_assets.cpp).
set(ARTSLAM_WEB_DIR ${CMAKE_BINARY_DIR}/web)
file(RELATIVE_PATH ARTSLAM_WEB_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_PREFIX}/${ARTSLAM_INSTALL_DATADIR}/web)
set_source_files_properties(web_assets.cpp PROPERTIES COMPILE_DEFINITIONS
  "ARTSLAM_BUILD_WEB_DIR=\"${ARTSLAM_WEB_DIR}\";ARTSLAM_WEB_FROM_BIN=\"${ARTSLAM_WEB_FROM_BIN}\"")

option(ARTSLAM_BUILD_WEB "Build the web viewer (needs Node.js >= 18 and npm: tools/setup.sh installs them)" ON)
if(ARTSLAM_BUILD_WEB)
  find_program(ARTSLAM_NODE node)
  find_program(ARTSLAM_NPM npm)
  if(NOT ARTSLAM_NODE OR NOT ARTSLAM_NPM)
    message(FATAL_ERROR "the web viewer needs Node.js and npm: run tools/setup.sh, or configure with -DARTSLAM_BUILD_WEB=OFF")
  endif()
  set(web ${CMAKE_CURRENT_SOURCE_DIR}/web)
  # npm ci puts the locked packages (three, esbuild, playwright-core) in server/web/node_modules.
  add_custom_command(OUTPUT ${web}/node_modules/.package-lock.json
                     COMMAND ${ARTSLAM_NPM} ci --no-audit --no-fund --loglevel=error
                     WORKING_DIRECTORY ${web}
                     DEPENDS ${web}/package.json ${web}/package-lock.json
                     COMMENT "npm ci (the viewer's packages)")
  file(GLOB ARTSLAM_WEB_SOURCES CONFIGURE_DEPENDS ${web}/src/*.js)
  add_custom_command(OUTPUT ${ARTSLAM_WEB_DIR}/index.html ${ARTSLAM_WEB_DIR}/viewer.js ${ARTSLAM_WEB_DIR}/viewer.css
                     COMMAND ${ARTSLAM_NODE} ${web}/build.mjs ${ARTSLAM_WEB_DIR}
                     WORKING_DIRECTORY ${web}
                     DEPENDS ${ARTSLAM_WEB_SOURCES} ${web}/index.html ${web}/viewer.css ${web}/favicon.svg ${web}/build.mjs
                             ${web}/node_modules/.package-lock.json
                     COMMENT "Building the web viewer")
  add_custom_target(artslam_web ALL DEPENDS ${ARTSLAM_WEB_DIR}/index.html)
  add_dependencies(artslam-server artslam_web)
  install(DIRECTORY ${ARTSLAM_WEB_DIR}/ DESTINATION ${ARTSLAM_INSTALL_DATADIR}/web)
endif()
