bpcm_example(uniaxial_compression SCRIPTS OPENMP)

# The command-line contract: a small run (single-particle replacement by default) ends with
# `peak_stress=<Pa>` near 14.5 MPa, and an unknown option or replacement is rejected with a bpcm:
# message.
if(BPCM_BUILD_TESTS)
  add_test(NAME example_uniaxial_compression
           COMMAND uniaxial_compression --elements 200
                   --csv ${CMAKE_CURRENT_BINARY_DIR}/check/stress_strain.csv)
  set_tests_properties(example_uniaxial_compression PROPERTIES
    PASS_REGULAR_EXPRESSION "\npeak_stress=14[45][0-9][0-9][0-9][0-9][0-9](\\.[0-9]*)?\n$"
    LABELS "example;no_sanitize")
  add_test(NAME example_uniaxial_compression_bad_option
           COMMAND uniaxial_compression --frobnicate 1)
  set_tests_properties(example_uniaxial_compression_bad_option PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: uniaxial_compression: unknown option '--frobnicate'"
    LABELS "example;no_sanitize")
  add_test(NAME example_uniaxial_compression_bad_replace
           COMMAND uniaxial_compression --replace some)
  set_tests_properties(example_uniaxial_compression_bad_replace PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: uniaxial_compression: --replace must be single, cluster or none, got 'some'"
    LABELS "example;no_sanitize")
  # Restart: the 200-element run with one checkpoint on the way (at 0.008 s of about 0.016 s,
  # before any element is replaced), and a run restarted from it, end with the same last six
  # lines (steps, replacements, peak, closing line) and the same curve CSV and VTK series.
  add_test(NAME example_uniaxial_compression_restart
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:uniaxial_compression>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/restart -DEVERY=0.008 -DLAST_LINES=6
                   "-DARGS=--elements;200;--vtk;${CMAKE_CURRENT_BINARY_DIR}/restart/run/vtk"
                   "-DFILES=stress_strain.csv;vtk/uniaxial_compression.pvd"
                   -P ${PROJECT_SOURCE_DIR}/examples/common/restart_check.cmake)
  set_tests_properties(example_uniaxial_compression_restart PROPERTIES
                       LABELS "example;no_sanitize")
endif()
