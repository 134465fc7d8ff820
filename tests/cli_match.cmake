# Runs `artslam match` on a short simulated drive (exact truth) and checks what it must give: started
# from identity, the match of scan 2 onto scan 0 (~1.6 m) is within 5 cm of the truth, and the truth
# leaves every facing surface within 2 cm of the geometry. Then a scan that does not exist.
set(dir ${WORK}/cli_match)
file(REMOVE_RECURSE ${dir})
execute_process(COMMAND ${ARTSLAM} sim --scenario noloop --frames 3 --seed 2 -o ${dir}/drive
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "artslam sim failed (${rc}): ${err}")
endif()

execute_process(COMMAND ${ARTSLAM} match ${dir}/drive --target 0 --source 2 --json ${dir}/match.json
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "artslam match failed (${rc}): ${err}")
endif()
message(STATUS "${out}")
file(READ ${dir}/match.json json)
string(JSON error_m GET "${json}" error_m)
string(JSON distance GET "${json}" truth distance_m)
string(JSON converged GET "${json}" converged)
if(error_m GREATER 0.05 OR distance LESS 1.0 OR NOT converged)
  message(FATAL_ERROR "unexpected match: ${json}")
endif()
foreach(axis x y z)
  string(JSON offset GET "${json}" surface_offsets_at_truth ${axis} median_m)
  string(JSON pairs GET "${json}" surface_offsets_at_truth ${axis} pairs)
  if(offset GREATER 0.02 OR offset LESS -0.02 OR pairs LESS 100)
    message(FATAL_ERROR "surfaces facing ${axis} are ${offset} m off at the truth (${pairs} pairs): ${json}")
  endif()
endforeach()

execute_process(COMMAND ${ARTSLAM} match ${dir}/drive --target 0 --source 7
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
string(FIND "${err}" "scan 7 does not exist: the dataset has 3 scans" found)
if(rc EQUAL 0 OR found EQUAL -1)
  message(FATAL_ERROR "a missing scan must fail with a clear message, got (${rc}): ${err}")
endif()
