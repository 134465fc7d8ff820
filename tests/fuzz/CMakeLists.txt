# One libFuzzer program per parser of outside input (docs/hardening.md). Each is a ctest that runs for
# ARTSLAM_FUZZ_SECONDS on its seed corpus (tests/fuzz/corpus/<name>); crashes found
# are kept in tests/fuzz/regressions/<name> and replayed first.
set(ARTSLAM_FUZZ_SECONDS 20 CACHE STRING "seconds each harness runs as a test")
file(GLOB harnesses CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${harnesses})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE artslam_api artslam_storage -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -E env ${CMAKE_CURRENT_SOURCE_DIR}/run_harness.sh $<TARGET_FILE:${name}> ${name}
                   ${CMAKE_CURRENT_SOURCE_DIR} ${corpus} ${ARTSLAM_FUZZ_SECONDS})
  set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
