bpcm_example(block_on_incline)

# The command-line contract: the last line is s=<metres>. θ = 30°, φj = 20°, no cohesion, 0.5 s:
# the block slides by ½ g (sin30° − cos30° tan20°)·0.25 = 0.2264 m (within 1 %: 0.224–0.229);
# with a bonded interface of cj = 20 kPa it stays put (docs/coupling.md: the tension at the upper
# edge, not the 2.13 kPa of the uniform formula, sets the threshold); an unknown option exits 2.
if(BUILD_TESTING OR BPCM_BUILD_TESTS)
  add_test(NAME example_block_on_incline
           COMMAND block_on_incline --time 0.5 --csv ${CMAKE_CURRENT_BINARY_DIR}/check/s.csv)
  set_tests_properties(example_block_on_incline PROPERTIES
    PASS_REGULAR_EXPRESSION "\ns=0\\.22[4-8][0-9]*\n$" LABELS "example")
  add_test(NAME example_block_on_incline_cohesion_holds
           COMMAND block_on_incline --time 0.5 --cohesion 20000)
  set_tests_properties(example_block_on_incline_cohesion_holds PROPERTIES
    PASS_REGULAR_EXPRESSION "\ns=-?[0-9]\\.?[0-9]*e-0[5-9]\n$|\ns=-?0\\.0000[0-9]*\n$"
    LABELS "example")
  add_test(NAME example_block_on_incline_rejects_unknown
           COMMAND block_on_incline --frobnicate 1)
  set_tests_properties(example_block_on_incline_rejects_unknown PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: block_on_incline: unknown option '--frobnicate'"
    LABELS "example")
  # Restart, 2D and 3D: a run to T, and one to T/2 with a checkpoint there continued to T by
  # --restart, end with the same s= line and the same CSV, byte for byte.
  add_test(NAME example_block_on_incline_restart
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:block_on_incline>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/restart -DT=0.5 -DHALF=0.25
                   -DFILES=block_on_incline.csv
                   -P ${PROJECT_SOURCE_DIR}/examples/common/restart_check.cmake)
  add_test(NAME example_block_on_incline_3d_restart
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:block_on_incline>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/restart_3d -DT=0.2 -DHALF=0.1
                   -DARGS=--dim\;3 -DFILES=block_on_incline.csv
                   -P ${PROJECT_SOURCE_DIR}/examples/common/restart_check.cmake)
  set_tests_properties(example_block_on_incline_restart example_block_on_incline_3d_restart
                       PROPERTIES LABELS "example")
endif()
