bpcm_example(sliding_particle)
target_compile_definitions(sliding_particle PRIVATE
  BPCM_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_sliding.py")

# A short run of the example as a test: the contract (last line s=...) and the physics (φ = 20°
# on 30° without rotation: s(0.5 s) = ½ g (sin30° − cos30° tan20°)·0.25 = 0.2263771 m).
if(BUILD_TESTING OR BPCM_BUILD_TESTS)
  add_test(NAME example_sliding_particle
           COMMAND sliding_particle --time 0.5 --out ${CMAKE_CURRENT_BINARY_DIR}/test_out)
  set_tests_properties(example_sliding_particle PROPERTIES
    PASS_REGULAR_EXPRESSION "s=0\\.22637[0-9]*\n?$" LABELS "example")
  add_test(NAME example_sliding_particle_rejects_unknown
           COMMAND sliding_particle --no-such-option)
  set_tests_properties(example_sliding_particle_rejects_unknown PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: sliding_particle: unknown option '--no-such-option'"
    LABELS "example")
endif()
