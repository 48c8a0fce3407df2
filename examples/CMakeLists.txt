# Each examples/<name>/ folder holds one program with its own CMakeLists.txt, and so does each
# examples/paper/<name>/ (the cases that reproduce the paper's figures). examples/common/
# holds what they share: the command line (cli.hpp on CLI11, landslide_cli.hpp) and
# checkpoint/restart (restart.hpp); examples/scenes/ the scenes that tests check too (the target
# bpcm_scenes, top-level CMakeLists.txt).
link_libraries(bpcm_scenes CLI11::CLI11)

# One example program, `name`, from the main.cpp of the calling folder: the library and the
# warnings; SCRIPTS passes the scripts folder (BPCM_SCRIPTS_DIR, for the PNG plots), OPENMP links
# OpenMP when it was found (--threads), MPI links bpcm::mpi when it was found (mpirun -np P).
function(bpcm_example name)
  cmake_parse_arguments(arg "SCRIPTS;OPENMP;MPI" "" "" ${ARGN})
  add_executable(${name} main.cpp)
  target_link_libraries(${name} PRIVATE bpcm::bpcm)
  target_compile_options(${name} PRIVATE ${bpcm_warnings})
  if(arg_SCRIPTS)
    target_compile_definitions(${name} PRIVATE BPCM_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
  endif()
  if(arg_OPENMP AND OpenMP_CXX_FOUND)
    target_link_libraries(${name} PRIVATE OpenMP::OpenMP_CXX)
  endif()
  if(arg_MPI AND TARGET bpcm::mpi)
    target_link_libraries(${name} PRIVATE bpcm::mpi)  # mpirun -np P: one decomposed run
  endif()
endfunction()

file(GLOB example_dirs CONFIGURE_DEPENDS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*
     ${CMAKE_CURRENT_SOURCE_DIR}/paper/*)
foreach(dir IN LISTS example_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
    # An example whose folder registers tests is one of the programs the tests run.
    get_property(example_tests DIRECTORY ${dir} PROPERTY TESTS)
    if(example_tests AND TARGET bpcm_test_programs)
      get_property(example_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
      add_dependencies(bpcm_test_programs ${example_targets})
    endif()
  endif()
endforeach()
