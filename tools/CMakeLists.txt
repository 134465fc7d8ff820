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

# Benchmarks (Google Benchmark): every tools/bench/bench_<name>.cpp is a program artslam_bench_<name>.
if(ARTSLAM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  set(ARTSLAM_BENCH_WITH_PCL bench_prefilter)
  set(ARTSLAM_BENCH_WITH_STORAGE bench_store bench_map_graph)
  set(ARTSLAM_BENCH_WITH_SERVER bench_server)
  file(GLOB ARTSLAM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_*.cpp)
  foreach(source IN LISTS ARTSLAM_BENCH_SOURCES)
    get_filename_component(name ${source} NAME_WE)
    string(REPLACE "bench_" "artslam_bench_" target ${name})
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE artslam_sim artslam_core benchmark::benchmark artslam_warnings)
    target_compile_definitions(${target} PRIVATE ARTSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    # Benchmarks that compare against PCL's implementations.
    if(name IN_LIST ARTSLAM_BENCH_WITH_PCL)
      target_link_libraries(${target} PRIVATE artslam_pcl)
    endif()
    if(name IN_LIST ARTSLAM_BENCH_WITH_STORAGE)
      target_link_libraries(${target} PRIVATE artslam_storage)
    endif()
    if(name IN_LIST ARTSLAM_BENCH_WITH_SERVER)
      target_link_libraries(${target} PRIVATE artslam_server)
    endif()
    # The map benchmark compares against OctoMap's own point-per-ray insertion.
    if(name STREQUAL bench_map)
      target_link_libraries(${target} PRIVATE octomap octomath)
    endif()
  endforeach()
endif()
