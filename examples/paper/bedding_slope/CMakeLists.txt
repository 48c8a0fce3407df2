bpcm_example(bedding_slope SCRIPTS OPENMP MPI)

# The command-line contract on short runs without plots: the closing line, 2D and 3D; an
# unknown option exits 2 with a bpcm: message. (Replacement, mass and repeatability are checked
# by tests/io/test_landslide_scenes.cpp.)
if(BPCM_BUILD_TESTS)
  add_test(NAME example_bedding_slope
           COMMAND bedding_slope --time 0.2 --frames 2 --no-plots
                   --out ${CMAKE_CURRENT_BINARY_DIR}/check)
  set_tests_properties(example_bedding_slope PROPERTIES
    PASS_REGULAR_EXPRESSION
      "frames=3 [^\n]*\nmass_initial=[^\n]*\n[^\n]*\nmax_displacement=[0-9.e+-]+ particles=[0-9]+ blocks=[0-9]+ time=0\\.(19|2)[0-9]*\n$"
    LABELS "example;no_sanitize")
  add_test(NAME example_bedding_slope_3d
           COMMAND bedding_slope --dim 3 --time 0.05 --frames 1 --no-plots
                   --out ${CMAKE_CURRENT_BINARY_DIR}/check_3d)
  set_tests_properties(example_bedding_slope_3d PROPERTIES
    PASS_REGULAR_EXPRESSION "max_displacement=[0-9.e+-]+ particles=[0-9]+ blocks=72 time=0\\.0(49|5)[0-9]*\n$"
    LABELS "example;no_sanitize")
  add_test(NAME example_bedding_slope_rejects_unknown COMMAND bedding_slope --frobnicate 1)
  set_tests_properties(example_bedding_slope_rejects_unknown PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: bedding_slope: unknown option '--frobnicate'"
    LABELS "example;no_sanitize")
  add_test(NAME example_bedding_slope_rejects_radius_ratio
           COMMAND bedding_slope --min-radius-ratio 1.5)
  set_tests_properties(example_bedding_slope_rejects_radius_ratio PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: bedding_slope: --min-radius-ratio must lie in \\[0, 1\\), got 1.5"
    LABELS "example;no_sanitize")
  # Restart: a run to 1.0 s, and one to 0.5 s with a checkpoint there continued to 1.0 s by
  # --restart, end with the same closing line, frame count, mass and bond counts, also when the
  # restart writes into an empty folder; a restart that asks for another scene than the
  # checkpoint's (--scale paper, --dim 2) stops with a bpcm: error.
  add_test(NAME example_bedding_slope_restart
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:bedding_slope>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/restart -DT=1.0 -DHALF=0.5
                   -DFRAMES=2 -DHALF_FRAMES=1 -DARGS=--no-plots -DELSEWHERE=ON
                   "-DMISMATCH=--scale;paper"
                   "-DMISMATCH_ERROR=bedding_slope: --restart [^ ]+ continues the scene --scale small, not --scale paper"
                   -P ${PROJECT_SOURCE_DIR}/examples/common/restart_check.cmake)
  set_tests_properties(example_bedding_slope_restart PROPERTIES LABELS "example;no_sanitize")
  add_test(NAME example_bedding_slope_3d_restart
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:bedding_slope>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/restart_3d -DT=0.06 -DHALF=0.03
                   -DFRAMES=2 -DHALF_FRAMES=1
                   "-DARGS=--no-plots;--dim;3" "-DMISMATCH=--dim;2"
                   "-DMISMATCH_ERROR=bedding_slope: --restart [^ ]+ continues the scene --dim 3, not --dim 2"
                   -P ${PROJECT_SOURCE_DIR}/examples/common/restart_check.cmake)
  set_tests_properties(example_bedding_slope_3d_restart PROPERTIES LABELS "example;no_sanitize")
endif()

# Decomposed on 2 and 3 ranks through the first breaking (elements replaced by random clusters
# from 4.47 s on): the one-rank closing lines, frames and monitors, byte for byte.
if(BPCM_BUILD_TESTS AND TARGET bpcm::mpi)
  add_test(NAME example_bedding_slope_ranks
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:bedding_slope>
                   -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/ranks
                   -DT=5.6 -DFRAMES=4 -DARGS=--no-plots
                   -P ${PROJECT_SOURCE_DIR}/examples/common/ranks_check.cmake)
  set_tests_properties(example_bedding_slope_ranks PROPERTIES
    LABELS "mpi;example;no_sanitize" PROCESSORS 2 TIMEOUT 600
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
endif()
