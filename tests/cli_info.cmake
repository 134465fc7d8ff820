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
