# Runs `artslam info --json` on the shipped HDL-32 fixture folder and checks the answer.
execute_process(COMMAND ${ARTSLAM} info ${FIXTURES}/hdl32_pair --json RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "artslam info failed (${rc}): ${err}")
endif()
string(JSON kind GET "${out}" kind)
string(JSON frames GET "${out}" frames)
string(JSON pmin GET "${out}" points min)
string(JSON pmax GET "${out}" points max)
if(NOT kind STREQUAL "pcd_folder" OR NOT frames EQUAL 2 OR NOT pmin EQUAL 69088 OR NOT pmax EQUAL 69792)
  message(FATAL_ERROR "unexpected info output: ${out}")
endif()
message(STATUS "info ok: ${out}")

# --extrinsics: the lever arm of a drive that has none (a PCD folder) from a YAML file; a wrong key is an error
# naming the file and the key.
set(yaml ${CMAKE_CURRENT_BINARY_DIR}/cli_info_extrinsics.yaml)
file(WRITE ${yaml} "T_lidar_imu:\n  translation: [0.5, -0.25, 1.0]\n  rpy_deg: [0, 0, 90]\n")
execute_process(COMMAND ${ARTSLAM} info ${FIXTURES}/hdl32_pair --json --extrinsics ${yaml} RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "artslam info --extrinsics failed (${rc}): ${err}")
endif()
string(JSON tx GET "${out}" calibration T_lidar_imu translation_m 0)
string(JSON qz GET "${out}" calibration T_lidar_imu rotation_xyzw 2)
if(NOT tx EQUAL 0.5 OR qz LESS 0.7071 OR qz GREATER 0.7072)
  message(FATAL_ERROR "unexpected extrinsics in: ${out}")
endif()
file(WRITE ${yaml} "T_lidar_imu:\n  translaton: [0.5, -0.25, 1.0]\n")
execute_process(COMMAND ${ARTSLAM} info ${FIXTURES}/hdl32_pair --extrinsics ${yaml} RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "cli_info_extrinsics.yaml: T_lidar_imu.translaton: unknown key")
  message(FATAL_ERROR "a misspelt extrinsics key was not an error naming it: ${err}")
endif()
message(STATUS "info --extrinsics ok")
