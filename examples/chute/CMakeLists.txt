# The chute benchmark runner (bench/peers/run_peers.sh): a settled LAMMPS data file, LAMMPS's
# gran/hooke/history contact model, periodic x (and y in 3D), frozen base (type 2).
add_executable(bpcm_chute main.cpp)
target_link_libraries(bpcm_chute PRIVATE bpcm::bpcm)
if(OpenMP_CXX_FOUND)
  target_link_libraries(bpcm_chute PRIVATE OpenMP::OpenMP_CXX)
endif()
target_compile_options(bpcm_chute PRIVATE ${bpcm_warnings} -march=native)

# The command-line contract: --help prints the usage and exits 0; an unknown option exits 2 with
# one bpcm: message. (The race itself is bench/peers/run_peers.sh.)
if(BPCM_BUILD_TESTS)
  add_test(NAME example_chute_help COMMAND bpcm_chute --help)
  set_tests_properties(example_chute_help PROPERTIES
    PASS_REGULAR_EXPRESSION "^usage: bpcm_chute --data FILE"
    LABELS "example;no_sanitize")
  add_test(NAME example_chute_rejects_unknown COMMAND bpcm_chute --frobnicate 1)
  set_tests_properties(example_chute_rejects_unknown PROPERTIES
    PASS_REGULAR_EXPRESSION "^bpcm: bpcm_chute: unknown option '--frobnicate'"
    LABELS "example;no_sanitize")
endif()
