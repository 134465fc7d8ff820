cmake_minimum_required(VERSION 3.22)
project(artslam VERSION 0.1.0 DESCRIPTION "ART-SLAM map server" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

option(ARTSLAM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ARTSLAM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# The sanitizer build: clang, every target instrumented with ASan + UBSan (any finding aborts), the whole
# test suite and the libFuzzer harnesses of every parser of outside input (tests/fuzz). tools/dev.sh test
# runs the suite and each harness for a short while in it; tools/fuzz.sh runs the harnesses longer.
option(ARTSLAM_FUZZ "ASan + UBSan build of everything, with the libFuzzer harnesses (needs clang)" OFF)
if(ARTSLAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ARTSLAM_FUZZ needs clang: cmake -DCMAKE_CXX_COMPILER=clang++ -DARTSLAM_FUZZ=ON")
  endif()
  # Line tables are enough for the reports' stacks (and a fraction of full debug information's size).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
                      -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
  # Coverage instrumentation for libFuzzer only where the harnesses look (the parsers of outside input): in the
  # rest (registration, the pipeline) it would only slow the suite that runs in this build.
  set(ARTSLAM_FUZZ_COVERAGE_DIRS core/io core/config core/types api storage/session_dataset.cpp)
  function(artslam_fuzz_coverage sources)
    foreach(source ${sources})
      file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${source})
      foreach(dir ${ARTSLAM_FUZZ_COVERAGE_DIRS})
        string(FIND "${rel}" "${dir}" at)
        if(at EQUAL 0)
          set_property(SOURCE ${source} APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
        endif()
      endforeach()
    endforeach()
  endfunction()
else()
  function(artslam_fuzz_coverage sources)
  endfunction()
endif()

# A ThreadSanitizer build (tools/dev.sh test runs the server and dispatch tests in it).
option(ARTSLAM_TSAN "ThreadSanitizer build of everything" OFF)
if(ARTSLAM_TSAN)
  if(ARTSLAM_FUZZ)
    message(FATAL_ERROR "ARTSLAM_TSAN and ARTSLAM_FUZZ (ASan) cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
  # Every program runs TBB on one thread (tests/sanitizers/serial_tbb.cpp says why); artslam_core adds it.
  set(ARTSLAM_TSAN_SERIAL_TBB ${CMAKE_SOURCE_DIR}/tests/sanitizers/serial_tbb.cpp)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Warnings apply to our targets only (PCL/VTK headers are included as SYSTEM).
add_library(artslam_warnings INTERFACE)
target_compile_options(artslam_warnings INTERFACE -Wall -Wextra -Wpedantic)

# --- Dependencies: Debian 12 packages only (see tools/setup.sh) ---------------------------------
# PCL's config pulls in VTK, whose MPI lookup fails; we need none of VTK (BUILD-NOTES).
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters kdtree search sample_consensus
             segmentation features registration octree)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(octomap REQUIRED)
find_package(SQLite3 REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# The API's HTTP server (api/http_server.cpp): event-driven, so slow clients hold no thread.
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd)
# ROS 1 bags (core/io/rosbag1.cpp): Debian's rosbag storage library and the sensor message headers. Its
# pkg-config file names a pluginlib.pc Debian does not ship, so the library is found directly.
pkg_check_modules(ROSCPP REQUIRED IMPORTED_TARGET roscpp_serialization rostime)
# Its headers include Debian's (ROS 2) pluginlib and class_loader, each one folder deeper than it expects.
find_library(ROSBAG_STORAGE_LIBRARY rosbag_storage REQUIRED)
add_library(artslam_rosbag INTERFACE)
target_link_libraries(artslam_rosbag INTERFACE ${ROSBAG_STORAGE_LIBRARY} PkgConfig::ROSCPP)
foreach(dir pluginlib class_loader rcutils rcpputils ament_index_cpp)
  target_include_directories(artslam_rosbag SYSTEM INTERFACE /usr/include/${dir})
endforeach()
# ROS 2 bags (core/io/mcap.cpp, ros2_bag.cpp): MCAP chunks and rosbag2 messages compressed with zstd or lz4
# frames, checked with zlib's CRC-32.
pkg_check_modules(COMPRESSION REQUIRED IMPORTED_TARGET libzstd liblz4 zlib)

# PCL as one interface target with SYSTEM includes, so its headers do not flood our warnings.
add_library(artslam_pcl INTERFACE)
target_include_directories(artslam_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(artslam_pcl INTERFACE ${PCL_LIBRARIES})
target_compile_definitions(artslam_pcl INTERFACE ${PCL_DEFINITIONS})

# --- Version, recorded in every output ---------------------------------------------------------
find_package(Git QUIET)
set(ARTSLAM_GIT "unknown")
if(GIT_FOUND AND EXISTS "${CMAKE_SOURCE_DIR}/.git")
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=10
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE ARTSLAM_GIT
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
configure_file(core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/artslam/version.hpp @ONLY)

include(GNUInstallDirs)
set(ARTSLAM_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/artslam)

add_subdirectory(core)
add_subdirectory(storage)
add_subdirectory(api)
if(ARTSLAM_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
add_subdirectory(server)
add_subdirectory(tools)

install(DIRECTORY configs/ DESTINATION ${ARTSLAM_INSTALL_DATADIR}/configs FILES_MATCHING PATTERN "*.yaml")

if(ARTSLAM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
