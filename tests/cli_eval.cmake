# Runs `artslam eval` on trajectories written here and checks the answers it must give:
# a truth along x (150 m) and an estimate shifted by (3, 4, 0) give ATE 5 m without alignment and 0
# with se3; the relative errors are 0 either way. Then the KITTI camera truth through --calib, and
# the errors for bad input.
set(dir ${WORK}/cli_eval)
file(REMOVE_RECURSE ${dir})
file(MAKE_DIRECTORY ${dir})
set(gt "")
set(est "")
set(cam "")
foreach(i RANGE 0 149)
  string(APPEND gt "1 0 0 ${i} 0 1 0 0 0 0 1 0\n")
  math(EXPR x "${i} + 3")
  string(APPEND est "1 0 0 ${x} 0 1 0 4 0 0 1 0\n")
  # The same LiDAR motion seen by KITTI's cam0 (z forward): P_i = Tr · T_velo_i · Tr⁻¹.
  string(APPEND cam "1 0 0 0 0 1 0 0 0 0 1 ${i}\n")
endforeach()
file(WRITE ${dir}/gt.txt "${gt}")
file(WRITE ${dir}/est.txt "${est}")
file(WRITE ${dir}/cam.txt "${cam}")
file(WRITE ${dir}/calib.txt "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nTr: 0 -1 0 0 0 0 -1 -0.08 1 0 0 -0.27\n")
file(WRITE ${dir}/short.txt "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n")

function(run_eval out_var)
  execute_process(COMMAND ${ARTSLAM} eval ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "artslam eval ${ARGN} failed (${rc}): ${err}")
  endif()
  set(${out_var} "${out}" PARENT_SCOPE)
endfunction()

# 1. No alignment: ATE is the offset, 5 m; KITTI and RPE see no error; plots next to the JSON.
run_eval(table --gt ${dir}/gt.txt --est ${dir}/est.txt --align none --json ${dir}/none/eval.json)
message(STATUS "${table}")
file(READ ${dir}/none/eval.json json)
string(JSON rmse GET "${json}" ate rmse)
string(JSON ate_max GET "${json}" ate max)
string(JSON t_err GET "${json}" kitti t_err_pct)
string(JSON segments GET "${json}" kitti segments)
string(JSON length0 GET "${json}" kitti lengths_m 0)
string(JSON rpe GET "${json}" rpe trans_rmse_m)
string(JSON frames GET "${json}" frames)
string(JSON align GET "${json}" align)
if(rmse LESS 4.999999 OR rmse GREATER 5.000001 OR ate_max GREATER 5.000001 OR t_err GREATER 1e-9
   OR NOT segments EQUAL 5 OR NOT length0 EQUAL 100 OR rpe GREATER 1e-9 OR NOT frames EQUAL 150
   OR NOT align STREQUAL "none")
  message(FATAL_ERROR "unexpected eval --align none result: ${json}")
endif()
foreach(svg trajectory.svg error_over_distance.svg)
  file(READ ${dir}/none/${svg} text)
  string(FIND "${text}" "<svg" start)
  string(FIND "${text}" "</svg>" end REVERSE)
  if(NOT start EQUAL 0 OR end EQUAL -1)
    message(FATAL_ERROR "${svg} is not an SVG document")
  endif()
endforeach()

# 2. se3 alignment removes the offset.
run_eval(table --gt ${dir}/gt.txt --est ${dir}/est.txt --json ${dir}/se3.json --plot-dir ${dir}/plots)
file(READ ${dir}/se3.json json)
string(JSON rmse GET "${json}" ate rmse)
if(rmse GREATER 1e-6 OR NOT EXISTS ${dir}/plots/trajectory.svg)
  message(FATAL_ERROR "unexpected eval --align se3 result: ${json}")
endif()

# 3. Camera truth + calib.txt: in the LiDAR frame it is the estimate's path exactly.
run_eval(table --gt ${dir}/cam.txt --calib ${dir}/calib.txt --est ${dir}/gt.txt --align none --json ${dir}/calib.json)
file(READ ${dir}/calib.json json)
string(JSON rmse GET "${json}" ate rmse)
if(rmse GREATER 1e-6)
  message(FATAL_ERROR "--calib did not bring the camera truth into the LiDAR frame: ${json}")
endif()

# 4. Bad input fails with the file named.
function(expect_failure needle)
  execute_process(COMMAND ${ARTSLAM} eval ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(FIND "${err}" "${needle}" pos)
  if(rc EQUAL 0 OR pos EQUAL -1)
    message(FATAL_ERROR "artslam eval ${ARGN}: expected failure naming '${needle}', got rc ${rc}: ${err}")
  endif()
endfunction()
expect_failure("short.txt has 2 poses but ${dir}/gt.txt has 150" --gt ${dir}/gt.txt --est ${dir}/short.txt)
expect_failure("${dir}/missing.txt" --gt ${dir}/missing.txt --est ${dir}/est.txt)
message(STATUS "eval ok")
