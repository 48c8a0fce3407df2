# The chute benchmark runner (bench/peers/run_peers.sh): a settled LAMMPS data file, LAMMPS's
# gran/hooke/history contact model, periodic x (and y in 3D), frozen base (type 2).
add_executable(bpcm_chute main.cpp)
target_link_libraries(bpcm_chute PRIVATE bpcm::bpcm)
if(OpenMP_CXX_FOUND)
  target_link_libraries(bpcm_chute PRIVATE OpenMP::OpenMP_CXX)
endif()
if(TARGET bpcm::mpi)
  target_link_libraries(bpcm_chute PRIVATE bpcm::mpi)  # mpirun -np P: one decomposed run
endif()
target_compile_options(bpcm_chute PRIVATE ${bpcm_warnings} -march=native)

# Its command line is the examples' shared one (examples/common/cli.hpp), whose --help and errors
# rsa_slope's CTest entries check.

# Decomposed runs (mpirun -np 2 and 3) against one rank, on a small layer written by layer.py.
if(TARGET bpcm::mpi AND BPCM_BUILD_TESTS AND DEFINED BPCM_PYTHON)
  add_test(NAME chute_ranks
           COMMAND ${CMAKE_COMMAND} -DCHUTE=$<TARGET_FILE:bpcm_chute> -DPYTHON=${BPCM_PYTHON}
                   -DLAYER=${CMAKE_CURRENT_SOURCE_DIR}/layer.py -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/chute_ranks
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_ranks.cmake)
  set_tests_properties(chute_ranks PROPERTIES LABELS "mpi;no_sanitize" PROCESSORS 2 TIMEOUT 600
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
endif()
