# artslam_core: the SLAM engine and its data formats. Knows nothing of SQLite or HTTP.
file(GLOB_RECURSE ARTSLAM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(artslam_core STATIC ${ARTSLAM_CORE_SOURCES})
artslam_fuzz_coverage("${ARTSLAM_CORE_SOURCES}")
target_include_directories(artslam_core PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
if(ARTSLAM_TSAN_SERIAL_TBB)
  target_sources(artslam_core INTERFACE ${ARTSLAM_TSAN_SERIAL_TBB})  # compiled into each program that links core
endif()
target_link_libraries(artslam_core
  PUBLIC Eigen3::Eigen Threads::Threads TBB::tbb nanoflann::nanoflann
  PRIVATE artslam_warnings artslam_pcl artslam_rosbag PkgConfig::COMPRESSION yaml-cpp nlohmann_json::nlohmann_json Ceres::ceres ${GeographicLib_LIBRARIES}
          octomap octomath)
target_include_directories(artslam_core SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
