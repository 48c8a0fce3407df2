bpcm_example(bedding_energy)

# A short run writes the budget and ends with its closing line; an unknown option exits 2.
if(BPCM_BUILD_TESTS)
  add_test(NAME example_bedding_energy
           COMMAND bedding_energy --time 0.3 --csv ${CMAKE_CURRENT_BINARY_DIR}/budget.csv)
  set_tests_properties(example_bedding_energy PROPERTIES
    PASS_REGULAR_EXPRESSION
      "steps=[0-9]+ replaced=[0-9]+ scale=[0-9.e+-]+ residual=[0-9.e+-]+ closure=[0-9.e+-]+ gain=[0-9.e+-]+ lift=[0-9.e+-]+\n$"
    LABELS "example;no_sanitize")
  add_test(NAME example_bedding_energy_rejects_unknown COMMAND bedding_energy --frobnicate 1)
  set_tests_properties(example_bedding_energy_rejects_unknown PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: bedding_energy: unknown option '--frobnicate'"
    LABELS "example;no_sanitize")
endif()
