# The chute benchmark runner (bench/peers/run_peers.sh): a settled LAMMPS data file, LAMMPS's
# gran/hooke/history contact model, periodic x (and y in 3D), frozen base (type 2).
add_executable(bpcm_chute main.cpp)
target_link_libraries(bpcm_chute PRIVATE bpcm::bpcm)
if(OpenMP_CXX_FOUND)
  target_link_libraries(bpcm_chute PRIVATE OpenMP::OpenMP_CXX)
endif()
target_compile_options(bpcm_chute PRIVATE ${bpcm_warnings} -march=native)

# No CTest entry: a test would make this -march=native build part of every `make test`. Its
# command line is the examples' shared one (examples/common/cli.hpp), whose --help and errors
# rsa_slope's CTest entries check.
