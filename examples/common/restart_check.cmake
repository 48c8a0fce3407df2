# The restart contract of an example, as a CTest script:
#   1. PROGRAM ARGS --time T --frames FRAMES                      (a plain run to T)
#   2. PROGRAM ARGS --time HALF --frames HALF_FRAMES --checkpoint-every HALF   (stops at T/2)
#   3. PROGRAM ARGS --time T --frames FRAMES --restart <the checkpoint of 2>  (same --out as 2)
# Run 3 must end with the same closing line as run 1, and report the same frame count, initial
# and final mass, replaced elements and broken bonds: its outputs continue those of run 2.
#   cmake -DPROGRAM=exe -DWORK=dir -DT=0.1 -DHALF=0.05 -DFRAMES=2 -DHALF_FRAMES=1
#         [-DARGS="--dim;3"] -P restart_check.cmake
foreach(var PROGRAM WORK T HALF FRAMES HALF_FRAMES)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "restart_check: ${var} is not set")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run_example name)
  execute_process(COMMAND ${PROGRAM} ${ARGS} --no-plots ${ARGN}
                  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  file(WRITE ${WORK}/${name}.txt "${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "restart_check: the ${name} run failed (${rc}):\n${out}\n${err}")
  endif()
  set(${name}_out "${out}" PARENT_SCOPE)
endfunction()

# The lines that must agree: frames=<n> (without the path), mass, replacement and bond counts,
# and the closing line.
function(summary text result)
  string(REGEX MATCH "frames=[0-9]+" frames "${text}")
  string(REGEX MATCH "mass_initial=[^\n]*" mass "${text}")
  string(REGEX MATCH "replaced_elements=[^\n]*" counts "${text}")
  string(REGEX MATCH "[^\n]*\n$" last "${text}")
  set(${result} "${frames}\n${mass}\n${counts}\n${last}" PARENT_SCOPE)
endfunction()

run_example(plain --time ${T} --frames ${FRAMES} --out ${WORK}/plain)
run_example(first_half --time ${HALF} --frames ${HALF_FRAMES} --checkpoint-every ${HALF}
            --out ${WORK}/restart)
file(GLOB checkpoints ${WORK}/restart/*checkpoint*.bpcm)
list(LENGTH checkpoints count)
if(NOT count EQUAL 1)
  message(FATAL_ERROR "restart_check: expected one checkpoint in ${WORK}/restart, found "
                      "${count}: ${checkpoints}\n${first_half_out}")
endif()
run_example(restarted --time ${T} --frames ${FRAMES} --out ${WORK}/restart --restart ${checkpoints})
if(NOT restarted_out MATCHES "restarted from ")
  message(FATAL_ERROR "restart_check: the restarted run does not say it restarted:\n${restarted_out}")
endif()
summary("${plain_out}" plain)
summary("${restarted_out}" restarted)
if(NOT plain STREQUAL restarted)
  message(FATAL_ERROR "restart_check: the restarted run differs from the plain run\n"
                      "plain:\n${plain}\nrestarted:\n${restarted}")
endif()
message(STATUS "restart_check: same ending after a restart at t = ${HALF}:\n${restarted}")
