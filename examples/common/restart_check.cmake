# The restart contract of an example, as a CTest script. For an example with --time (the
# landslides):
#   1. PROGRAM ARGS --time T --frames FRAMES                      (a plain run to T)
#   2. PROGRAM ARGS --time HALF --frames HALF_FRAMES --checkpoint-every HALF   (stops at T/2)
#   3. PROGRAM ARGS --time T --frames FRAMES --restart <the checkpoint of 2>  (same --out as 2)
# Run 3 must end with the same closing line as run 1, and report the same frame count, initial
# and final mass, replaced elements and broken bonds: its outputs continue those of run 2. The
# files FILES (relative to the --out folders) must be byte for byte the same in runs 1 and 3.
#   cmake -DPROGRAM=exe -DWORK=dir -DT=0.1 -DHALF=0.05 [-DFRAMES=2 -DHALF_FRAMES=1]
#         [-DARGS="--no-plots;--dim;3"] [-DFILES=a.csv] [-DELSEWHERE=ON]
#         [-DMISMATCH="--scale;paper" -DMISMATCH_ERROR=regex] -P restart_check.cmake
# (without FRAMES no --frames is passed). With ELSEWHERE, run 3 is repeated into an empty --out
# folder: same ending, its monitors start at the restart (header, then the rows of run 1 from
# there on; the last row equal to run 1's). With MISMATCH, a restart that adds those options
# (another scene than the checkpoint's) must fail with a bpcm: error matching MISMATCH_ERROR.
# For an example that runs to its own end (uniaxial_compression), with -DEVERY=S instead of T:
#   1. PROGRAM ARGS --checkpoint-every EVERY --out WORK/run  (one checkpoint on the way)
#   2. PROGRAM ARGS --out WORK/run --restart <that checkpoint>
# Run 2 must end with the same LAST_LINES lines as run 1, and the files FILES (relative to
# WORK/run) must come out byte for byte as run 1 left them.
if(DEFINED EVERY)
  set(required PROGRAM WORK EVERY LAST_LINES)
else()
  set(required PROGRAM WORK T HALF)
endif()
foreach(var IN LISTS required)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "restart_check: ${var} is not set")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run_example name)
  execute_process(COMMAND ${PROGRAM} ${ARGS} ${ARGN}
                  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  file(WRITE ${WORK}/${name}.txt "${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "restart_check: the ${name} run failed (${rc}):\n${out}\n${err}")
  endif()
  set(${name}_out "${out}" PARENT_SCOPE)
endfunction()

include(${CMAKE_CURRENT_LIST_DIR}/closing_lines.cmake)  # summary()

function(the_checkpoint folder result)
  file(GLOB checkpoints ${folder}/*checkpoint*.bpcm)
  list(LENGTH checkpoints count)
  if(NOT count EQUAL 1)
    message(FATAL_ERROR "restart_check: expected one checkpoint in ${folder}, found "
                        "${count}: ${checkpoints}")
  endif()
  set(${result} ${checkpoints} PARENT_SCOPE)
endfunction()

# The files FILES must be the same, byte for byte, under `plain_dir` and `restart_dir`.
function(require_same_files plain_dir restart_dir)
  foreach(f IN LISTS FILES)
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${plain_dir}/${f} ${restart_dir}/${f}
                    RESULT_VARIABLE differ)
    if(differ)
      message(FATAL_ERROR "restart_check: ${f} of the restarted run differs from the plain run's")
    endif()
  endforeach()
endfunction()

function(require_restarted text)
  if(NOT text MATCHES "restarted from ")
    message(FATAL_ERROR "restart_check: the restarted run does not say it restarted:\n${text}")
  endif()
endfunction()

if(DEFINED EVERY)
  run_example(plain --checkpoint-every ${EVERY} --out ${WORK}/run)
  foreach(f IN LISTS FILES)
    configure_file(${WORK}/run/${f} ${WORK}/plain_files/${f} COPYONLY)
  endforeach()
  the_checkpoint(${WORK}/run checkpoint)
  run_example(restarted --out ${WORK}/run --restart ${checkpoint})
  require_restarted("${restarted_out}")
  foreach(name plain restarted)
    string(REGEX REPLACE "\n$" "" text "${${name}_out}")
    string(REPLACE ";" "<semicolon>" text "${text}")  # a ';' in a line would split it
    string(REPLACE "\n" ";" lines "${text}")
    list(LENGTH lines n)
    math(EXPR first "${n} - ${LAST_LINES}")
    list(SUBLIST lines ${first} ${LAST_LINES} tail)
    string(REPLACE ";" "\n" ${name} "${tail}")
    string(REPLACE "<semicolon>" ";" ${name} "${${name}}")
  endforeach()
  if(NOT plain STREQUAL restarted)
    message(FATAL_ERROR "restart_check: the restarted run ends differently\n"
                        "plain:\n${plain}\nrestarted:\n${restarted}")
  endif()
  require_same_files(${WORK}/plain_files ${WORK}/run)
  message(STATUS "restart_check: same ending and files (${FILES}) after a restart from "
                 "${checkpoint}:\n${restarted}")
  return()
endif()

set(full_frames "")
set(half_frames "")
if(DEFINED FRAMES)
  set(full_frames --frames ${FRAMES})
  set(half_frames --frames ${HALF_FRAMES})
endif()
run_example(plain --time ${T} ${full_frames} --out ${WORK}/plain)
run_example(first_half --time ${HALF} ${half_frames} --checkpoint-every ${HALF}
            --out ${WORK}/restart)
the_checkpoint(${WORK}/restart checkpoint)
run_example(restarted --time ${T} ${full_frames} --out ${WORK}/restart --restart ${checkpoint})
require_restarted("${restarted_out}")
summary("${plain_out}" plain)
summary("${restarted_out}" restarted)
if(NOT plain STREQUAL restarted)
  message(FATAL_ERROR "restart_check: the restarted run differs from the plain run\n"
                      "plain:\n${plain}\nrestarted:\n${restarted}")
endif()
require_same_files(${WORK}/plain ${WORK}/restart)

function(last_line path result)
  file(STRINGS ${path} lines)
  list(GET lines -1 last)
  set(${result} "${last}" PARENT_SCOPE)
endfunction()

if(ELSEWHERE)
  run_example(elsewhere --time ${T} ${full_frames} --out ${WORK}/elsewhere --restart ${checkpoint})
  require_restarted("${elsewhere_out}")
  summary("${elsewhere_out}" elsewhere)
  if(NOT plain STREQUAL elsewhere)
    message(FATAL_ERROR "restart_check: the restart into an empty folder differs from the plain "
                        "run\nplain:\n${plain}\nelsewhere:\n${elsewhere}")
  endif()
  foreach(csv globals.csv points.csv)
    if(EXISTS ${WORK}/plain/${csv})
      file(STRINGS ${WORK}/plain/${csv} plain_rows)
      file(STRINGS ${WORK}/elsewhere/${csv} new_rows)
      list(GET plain_rows 0 plain_header)
      list(GET new_rows 0 new_header)
      list(GET plain_rows -1 plain_last)
      list(GET new_rows -1 new_last)
      list(LENGTH plain_rows n_plain)
      list(LENGTH new_rows n_new)
      if(NOT plain_header STREQUAL new_header OR NOT plain_last STREQUAL new_last
         OR NOT n_new LESS n_plain OR n_new LESS 2)
        message(FATAL_ERROR "restart_check: ${csv} of the restart into an empty folder is not "
                            "the plain run's from the restart on (${n_new} of ${n_plain} lines)")
      endif()
    endif()
  endforeach()
endif()

if(DEFINED MISMATCH)
  execute_process(COMMAND ${PROGRAM} ${ARGS} ${MISMATCH} --time ${T} --out ${WORK}/mismatch
                          --restart ${checkpoint}
                  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  if(rc EQUAL 0 OR NOT "${out}${err}" MATCHES "bpcm: ${MISMATCH_ERROR}")
    message(FATAL_ERROR "restart_check: a restart with ${MISMATCH} (another scene) did not stop "
                        "with 'bpcm: ${MISMATCH_ERROR}' (${rc}):\n${out}\n${err}")
  endif()
  if(EXISTS ${WORK}/mismatch)
    file(GLOB written ${WORK}/mismatch/*)
    if(written)
      message(FATAL_ERROR "restart_check: the refused restart wrote ${written}")
    endif()
  endif()
endif()

message(STATUS "restart_check: same ending and files (${FILES}) after a restart at "
               "t = ${HALF}:\n${restarted}")
