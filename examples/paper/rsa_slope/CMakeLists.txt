bpcm_example(rsa_slope SCRIPTS OPENMP MPI)

# The command-line contract on a short run (0.05 s of the small case, no plots): frames written,
# mass kept to round-off (no replacement here), the closing line; an unknown option exits 2.
if(BPCM_BUILD_TESTS)
  add_test(NAME example_rsa_slope
           COMMAND rsa_slope --time 0.05 --frames 1 --no-plots
                   --out ${CMAKE_CURRENT_BINARY_DIR}/check)
  set_tests_properties(example_rsa_slope PROPERTIES
    PASS_REGULAR_EXPRESSION
      "frames=2 [^\n]*\nmass_initial=[^\n]* relative_mass_change=0\n[^\n]*\nmax_displacement=[0-9.e+-]+ particles=[0-9]+ blocks=3 time=0\\.0(49|5)[0-9]*\n$"
    LABELS "example;no_sanitize")
  add_test(NAME example_rsa_slope_rejects_unknown COMMAND rsa_slope --frobnicate 1)
  set_tests_properties(example_rsa_slope_rejects_unknown PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: rsa_slope: unknown option '--frobnicate'"
    LABELS "example;no_sanitize")
  # Restart: a run to 0.02 s, and one to 0.01 s with a checkpoint there continued to 0.02 s by
  # --restart, end with the same closing line, frame count, mass and bond counts; a restart that
  # asks for the paper scene from this small-scene checkpoint stops before building it.
  add_test(NAME example_rsa_slope_restart
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:rsa_slope>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/restart -DT=0.02 -DHALF=0.01
                   -DFRAMES=2 -DHALF_FRAMES=1 -DARGS=--no-plots "-DMISMATCH=--scale;paper"
                   "-DMISMATCH_ERROR=rsa_slope: --restart [^ ]+ continues the scene --scale small, not --scale paper"
                   -P ${PROJECT_SOURCE_DIR}/examples/common/restart_check.cmake)
  set_tests_properties(example_rsa_slope_restart PROPERTIES LABELS "example;no_sanitize")
  add_test(NAME example_rsa_slope_rejects_bad_interval COMMAND rsa_slope --checkpoint-every 2s)
  set_tests_properties(example_rsa_slope_rejects_bad_interval PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: rsa_slope: option --checkpoint-every needs a number, got '2s'"
    LABELS "example;no_sanitize")
  add_test(NAME example_rsa_slope_rejects_missing_value COMMAND rsa_slope --time)
  set_tests_properties(example_rsa_slope_rejects_missing_value PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: rsa_slope: option --time needs a value"
    LABELS "example;no_sanitize")
  if(TARGET bpcm::mpi)
    # Decomposed on 2 and 3 ranks: the one-rank closing lines, frames and monitors, byte for
    # byte; a checkpoint of 2 ranks continued on 3 ends the same.
    add_test(NAME example_rsa_slope_ranks
             COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:rsa_slope>
                     -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/ranks
                     -DT=0.04 -DFRAMES=2 -DHALF=0.02 -DHALF_FRAMES=1 -DARGS=--no-plots
                     -P ${PROJECT_SOURCE_DIR}/examples/common/ranks_check.cmake)
    set_tests_properties(example_rsa_slope_ranks PROPERTIES
      LABELS "mpi;example;no_sanitize" PROCESSORS 2 TIMEOUT 600
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
  else()
    # Built without MPI, under mpirun on two ranks (as OpenMPI tells its processes) it stops
    # before building anything.
    add_test(NAME example_rsa_slope_refuses_ranks COMMAND rsa_slope --time 0.01)
    set_tests_properties(example_rsa_slope_refuses_ranks PROPERTIES
      ENVIRONMENT "OMPI_COMM_WORLD_SIZE=2"
      PASS_REGULAR_EXPRESSION "bpcm: rsa_slope: started as one of 2 MPI ranks \\(OMPI_COMM_WORLD_SIZE\\); built without MPI it runs on one rank"
      LABELS "example;no_sanitize")
  endif()
  add_test(NAME example_rsa_slope_help COMMAND rsa_slope --help)
  set_tests_properties(example_rsa_slope_help PROPERTIES
    PASS_REGULAR_EXPRESSION "^usage: rsa_slope \\[--scale small\\|paper\\][^\n]*\nUsage: [^\n]*\n\nOptions:\n"
    LABELS "example;no_sanitize")
  add_test(NAME example_rsa_slope_rejects_missing_restart
           COMMAND rsa_slope --restart ${CMAKE_CURRENT_BINARY_DIR}/no_such_checkpoint.bpcm)
  set_tests_properties(example_rsa_slope_rejects_missing_restart PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: checkpoint [^\n]*no_such_checkpoint.bpcm: cannot open for reading"
    LABELS "example;no_sanitize")
endif()
