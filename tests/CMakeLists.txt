find_package(GTest REQUIRED)
include(GoogleTest)

# Child-process deadlines in the tests are multiplied by this: sanitizer builds run every program slower
# (TSan's `artslam sim` of the process tests outlasted their Release deadlines).
if(ARTSLAM_TSAN)
  set(ARTSLAM_TEST_SLOWDOWN 10)
elseif(ARTSLAM_FUZZ)
  set(ARTSLAM_TEST_SLOWDOWN 3)
else()
  set(ARTSLAM_TEST_SLOWDOWN 1)
endif()

# A throwaway PostgreSQL 15 + PostGIS for the suites that run on both store engines (issue 16): started once
# per test run (a CTest fixture), on a Unix socket in a private folder only, stopped and removed at the end.
string(MD5 ARTSLAM_BUILD_HASH "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${ARTSLAM_BUILD_HASH}" 0 10 ARTSLAM_BUILD_HASH)
set(ARTSLAM_TEST_PG_DIR "/tmp/artslam-pg-${ARTSLAM_BUILD_HASH}")  # short: a socket path has ~100 bytes
set(ARTSLAM_TEST_PG_URL "postgresql://artslam@/artslam?host=${ARTSLAM_TEST_PG_DIR}&port=5432")
add_test(NAME postgres_start COMMAND ${PROJECT_SOURCE_DIR}/tools/postgres/test_server.sh start ${ARTSLAM_TEST_PG_DIR} 5432)
add_test(NAME postgres_stop COMMAND ${PROJECT_SOURCE_DIR}/tools/postgres/test_server.sh stop ${ARTSLAM_TEST_PG_DIR})
set_tests_properties(postgres_start PROPERTIES FIXTURES_SETUP postgres LABELS postgres)
set_tests_properties(postgres_stop PROPERTIES FIXTURES_CLEANUP postgres LABELS postgres)
set(ARTSLAM_POSTGRES_SUITES storage server cli cluster)

# One test program per library keeps link time low; every .cpp in the folder is a test file.
# Helper programs (tests/<dir>/*_writer.cpp, with their own main) are not test files.
function(artslam_test_suite name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  list(FILTER sources EXCLUDE REGEX "_writer\\.cpp$")
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main GTest::gmock artslam_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE ARTSLAM_TEST_SLOWDOWN=${ARTSLAM_TEST_SLOWDOWN}
    ARTSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ARTSLAM_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
  set(extra)
  if(dir IN_LIST ARTSLAM_POSTGRES_SUITES)
    set(extra FIXTURES_REQUIRED postgres ENVIRONMENT "ARTSLAM_TEST_POSTGRES=${ARTSLAM_TEST_PG_URL}")
  endif()
  if(dir STREQUAL "cluster")
    list(APPEND extra RUN_SERIAL TRUE)  # four servers and six drives at once: alone, so no other test starves
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 NO_PRETTY_VALUES PROPERTIES LABELS ${dir} ${extra})
endfunction()

# OctoMap too: the octree test reads the .bt back with OctoMap itself.
artslam_test_suite(artslam_core_tests core artslam_core nlohmann_json::nlohmann_json octomap octomath)
artslam_test_suite(artslam_storage_tests storage artslam_storage)

# The durability test SIGKILLs this writer at random moments (tests/storage/test_durability.cpp).
add_executable(artslam_crash_writer storage/crash_writer.cpp)
target_link_libraries(artslam_crash_writer PRIVATE artslam_storage artslam_warnings)
target_include_directories(artslam_crash_writer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(artslam_storage_tests artslam_crash_writer)
target_compile_definitions(artslam_storage_tests PRIVATE ARTSLAM_CRASH_WRITER="$<TARGET_FILE:artslam_crash_writer>")
artslam_test_suite(artslam_api_tests api artslam_api)
# The sim suite also drives the session recorder (storage) with simulated drives.
artslam_test_suite(artslam_sim_tests sim artslam_sim artslam_storage)
# ROS 2 bags are written by independent npm writers (tools/bags/package.json) from simulated drives.
find_program(ARTSLAM_NODE node REQUIRED)
find_program(ARTSLAM_NPM npm REQUIRED)
set(bags ${PROJECT_SOURCE_DIR}/tools/bags)
add_custom_command(OUTPUT ${bags}/node_modules/.package-lock.json
                   COMMAND ${ARTSLAM_NPM} ci --no-audit --no-fund --loglevel=error
                   WORKING_DIRECTORY ${bags}
                   DEPENDS ${bags}/package.json ${bags}/package-lock.json
                   COMMENT "npm ci (the ROS 2 bag writers' packages)")
add_custom_target(artslam_bag_writers ALL DEPENDS ${bags}/node_modules/.package-lock.json)
add_dependencies(artslam_sim_tests artslam_bag_writers)
target_compile_definitions(artslam_sim_tests PRIVATE ARTSLAM_NODE="${ARTSLAM_NODE}")

# The real server: in-process (tests/server/app_harness.hpp) and as processes (artslam-server, artslam).
artslam_test_suite(artslam_server_tests server artslam_server)
add_dependencies(artslam_server_tests artslam-server artslam)
target_compile_definitions(artslam_server_tests PRIVATE ARTSLAM_SERVER="$<TARGET_FILE:artslam-server>"
                           ARTSLAM_CLI="$<TARGET_FILE:artslam>" ARTSLAM_NODE="${ARTSLAM_NODE}")
add_dependencies(artslam_server_tests artslam_bag_writers)

# Several server processes on one PostgreSQL store (issue 16), run alone.
artslam_test_suite(artslam_cluster_tests cluster artslam_storage)
add_dependencies(artslam_cluster_tests artslam-server artslam)
target_compile_definitions(artslam_cluster_tests PRIVATE ARTSLAM_SERVER="$<TARGET_FILE:artslam-server>"
                           ARTSLAM_CLI="$<TARGET_FILE:artslam>")
target_link_libraries(artslam_cluster_tests PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)

# The layering rule of DESIGN §2, checked on the sources: dependencies point down only.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
set_tests_properties(layering PROPERTIES LABELS meta)

# End-to-end checks of the command-line tool on shipped fixtures.
add_test(NAME cli_info_hdl32 COMMAND ${CMAKE_COMMAND} -DARTSLAM=$<TARGET_FILE:artslam>
         -DFIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/fixtures -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_info.cmake)
set_tests_properties(cli_info_hdl32 PROPERTIES LABELS cli)

add_test(NAME cli_eval COMMAND ${CMAKE_COMMAND} -DARTSLAM=$<TARGET_FILE:artslam> -DWORK=${CMAKE_CURRENT_BINARY_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_eval.cmake)
set_tests_properties(cli_eval PROPERTIES LABELS cli)

add_test(NAME cli_match COMMAND ${CMAKE_COMMAND} -DARTSLAM=$<TARGET_FILE:artslam> -DWORK=${CMAKE_CURRENT_BINARY_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_match.cmake)
set_tests_properties(cli_match PROPERTIES LABELS cli)

add_test(NAME cli_store COMMAND ${CMAKE_COMMAND} -DARTSLAM=$<TARGET_FILE:artslam> -DWORK=${CMAKE_CURRENT_BINARY_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_store.cmake)
set_tests_properties(cli_store PROPERTIES LABELS cli)

# The web viewer in a real browser: headless Chromium (Debian's chromium package) driven by playwright-core
# against artslam-server on loopback (tests/web/viewer_e2e.mjs). tools/dev.sh test requires it
# (-DARTSLAM_REQUIRE_BROWSER_TESTS=ON); elsewhere it is left out when Chromium is missing.
option(ARTSLAM_REQUIRE_BROWSER_TESTS "Fail to configure when the browser test cannot run" OFF)
find_program(ARTSLAM_CHROMIUM chromium)
if(ARTSLAM_BUILD_WEB AND ARTSLAM_CHROMIUM)
  add_test(NAME web_viewer
           COMMAND ${ARTSLAM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer_e2e.mjs
                   --artslam $<TARGET_FILE:artslam> --server $<TARGET_FILE:artslam-server>
                   --web-dir ${PROJECT_SOURCE_DIR}/server/web --work ${CMAKE_CURRENT_BINARY_DIR}/web_viewer
                   --chromium ${ARTSLAM_CHROMIUM} --frames 150 --speed 15 --min-loops 1
                   --screenshot ${CMAKE_CURRENT_BINARY_DIR}/web_viewer.png)
  set_tests_properties(web_viewer PROPERTIES LABELS browser TIMEOUT 400)
elseif(ARTSLAM_REQUIRE_BROWSER_TESTS)
  message(FATAL_ERROR "the browser test needs the web viewer (ARTSLAM_BUILD_WEB) and Chromium (tools/setup.sh installs it)")
else()
  message(STATUS "web_viewer test left out: no Chromium (tools/setup.sh installs it)")
endif()

# The viewer's plain-JavaScript parts, without a browser (node --test).
if(ARTSLAM_BUILD_WEB)
  add_test(NAME web_unit COMMAND ${ARTSLAM_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer_unit.test.mjs)
  set_tests_properties(web_unit PROPERTIES LABELS web)
endif()
