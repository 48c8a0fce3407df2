# A landslide example decomposed among MPI ranks, as a CTest script (cmake -P):
#   1. PROGRAM ARGS --time T --frames FRAMES --out WORK/ranks_1                   one rank
#   2. MPIEXEC -np P --oversubscribe PROGRAM ARGS --time T --frames FRAMES --out WORK/ranks_P
#      for each P of RANKS
# Every run 2 is the one-rank run bit for bit (mpi/distributed_model.hpp): it must print the
# closing lines of run 1 (frame count, masses, replaced elements and broken bonds, the last
# line) and `ranks=P` in its throughput line, and write the same frames and monitors (every
# .vtu, globals.csv, points.csv) byte for byte. With HALF, a checkpoint written at HALF on the
# first P of RANKS is continued on the second by --restart and must end as run 1, with its
# frames and the last rows of its monitors:
#   3. MPIEXEC -np P1 PROGRAM ARGS --time HALF --frames HALF_FRAMES --checkpoint-every HALF
#      --out WORK/restart
#   4. MPIEXEC -np P2 PROGRAM ARGS --time T --frames FRAMES --restart <that checkpoint>
#      --out WORK/restart
# (HALF_FRAMES frames to HALF at the interval of FRAMES to T).
#   cmake -DPROGRAM=exe -DMPIEXEC=mpiexec -DWORK=dir -DT=0.04 -DFRAMES=2 -DARGS=--no-plots
#         [-DRANKS="2;3"] [-DHALF=0.02 -DHALF_FRAMES=1] -P ranks_check.cmake
foreach(var PROGRAM MPIEXEC WORK T FRAMES ARGS)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "ranks_check: ${var} is not set")
  endif()
endforeach()
if(NOT DEFINED RANKS)
  set(RANKS 2 3)
endif()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run_example name)
  execute_process(COMMAND ${ARGN} OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  file(WRITE ${WORK}/${name}.txt "${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ranks_check: the ${name} run failed (${rc}):\n${out}\n${err}")
  endif()
  set(${name}_out "${out}" PARENT_SCOPE)
endfunction()

include(${CMAKE_CURRENT_LIST_DIR}/closing_lines.cmake)  # summary()

# Every file of run 1 that matches one of the globs after `what` is in `dir`, byte for byte.
function(require_same_files dir what)
  set(globs "")
  foreach(pattern IN LISTS ARGN)
    list(APPEND globs ${WORK}/ranks_1/${pattern})
  endforeach()
  file(GLOB written RELATIVE ${WORK}/ranks_1 ${globs})
  list(LENGTH written count)
  if(count LESS 3)
    message(FATAL_ERROR "ranks_check: the one-rank run wrote only ${written}")
  endif()
  foreach(f IN LISTS written)
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/ranks_1/${f} ${dir}/${f}
                    RESULT_VARIABLE differ)
    if(differ)
      message(FATAL_ERROR "ranks_check: ${f} of ${what} differs from the one-rank run's")
    endif()
  endforeach()
  set(compared ${count} PARENT_SCOPE)
endfunction()

function(require_same_ending text what)
  summary("${ranks_1_out}" one)
  summary("${text}" many)
  if(NOT one STREQUAL many)
    message(FATAL_ERROR "ranks_check: ${what} ends differently from one rank\n"
                        "one rank:\n${one}\n${what}:\n${many}")
  endif()
endfunction()

run_example(ranks_1 ${PROGRAM} ${ARGS} --time ${T} --frames ${FRAMES} --out ${WORK}/ranks_1)
foreach(np IN LISTS RANKS)
  run_example(ranks_${np} ${MPIEXEC} -np ${np} --oversubscribe ${PROGRAM} ${ARGS} --time ${T}
              --frames ${FRAMES} --out ${WORK}/ranks_${np})
  if(NOT ranks_${np}_out MATCHES "steps=[0-9]+ [^\n]* ranks=${np} threads=[0-9]+\n")
    message(FATAL_ERROR "ranks_check: the throughput line of ${np} ranks does not say "
                        "ranks=${np}:\n${ranks_${np}_out}")
  endif()
  require_same_ending("${ranks_${np}_out}" "${np} ranks")
  require_same_files(${WORK}/ranks_${np} "${np} ranks" *.vtu *.csv)
  message(STATUS "ranks_check: ${np} ranks: the one-rank ending and ${compared} files")
endforeach()

if(DEFINED HALF)
  list(GET RANKS 0 first)
  list(GET RANKS 1 second)
  run_example(first_part ${MPIEXEC} -np ${first} --oversubscribe ${PROGRAM} ${ARGS} --time ${HALF}
              --frames ${HALF_FRAMES} --checkpoint-every ${HALF} --out ${WORK}/restart)
  file(GLOB checkpoints ${WORK}/restart/*checkpoint*.bpcm)
  list(LENGTH checkpoints count)
  if(NOT count EQUAL 1)
    message(FATAL_ERROR "ranks_check: expected one checkpoint from ${first} ranks, found "
                        "${count}: ${checkpoints}")
  endif()
  run_example(second_part ${MPIEXEC} -np ${second} --oversubscribe ${PROGRAM} ${ARGS}
              --time ${T} --frames ${FRAMES} --out ${WORK}/restart --restart ${checkpoints})
  if(NOT second_part_out MATCHES "restarted from ")
    message(FATAL_ERROR "ranks_check: the restarted run does not say it restarted:\n"
                        "${second_part_out}")
  endif()
  require_same_ending("${second_part_out}"
                      "a restart on ${second} ranks of ${first} ranks' checkpoint")
  # The frames; the monitors sample every T/200 after the restart and every HALF/200 before
  # it, so only their last rows, at T, are compared.
  require_same_files(${WORK}/restart "the restart on ${second} ranks" *.vtu)
  foreach(csv globals.csv points.csv)
    file(STRINGS ${WORK}/ranks_1/${csv} one_rows)
    file(STRINGS ${WORK}/restart/${csv} restart_rows)
    list(GET one_rows -1 one_last)
    list(GET restart_rows -1 restart_last)
    if(NOT one_last STREQUAL restart_last)
      message(FATAL_ERROR "ranks_check: the last row of ${csv} after the restart on ${second} "
                          "ranks differs from one rank's:\n${restart_last}\n${one_last}")
    endif()
  endforeach()
  message(STATUS "ranks_check: ${first} ranks' checkpoint at ${HALF} continued on ${second} "
                 "ranks: the one-rank ending and ${compared} files")
endif()
