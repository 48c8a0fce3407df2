bpcm_example(gmsh_slope SCRIPTS OPENMP MPI)

# --help exits 0 with the synopsis; a bad option exits 2 naming it.
if(BPCM_BUILD_TESTS)
  add_test(NAME example_gmsh_slope_help COMMAND gmsh_slope --help)
  set_tests_properties(example_gmsh_slope_help PROPERTIES
    PASS_REGULAR_EXPRESSION "^usage: gmsh_slope \\[--mesh FILE.msh\\][^\n]*\nUsage: "
    LABELS "example;no_sanitize")
  add_test(NAME example_gmsh_slope_rejects_unknown COMMAND gmsh_slope --frobnicate 1)
  set_tests_properties(example_gmsh_slope_rejects_unknown PROPERTIES
    PASS_REGULAR_EXPRESSION "bpcm: gmsh_slope: unknown option '--frobnicate'"
    LABELS "example;no_sanitize")
endif()

# The shipped slope.geo meshed by Debian's gmsh (msh 4.1 ASCII, what io/gmsh_reader.hpp reads)
# into the build folder, with its materials file beside it: the program's default --mesh.
find_program(BPCM_GMSH gmsh)
if(NOT BPCM_GMSH)
  message(STATUS "bpcm: gmsh not found: examples/gmsh_slope builds without its default mesh and "
                 "its run is skipped (apt-get install gmsh)")
  if(BPCM_BUILD_TESTS)
    add_test(NAME example_gmsh_slope
             COMMAND ${CMAKE_COMMAND} -E echo "skipped: gmsh not found when CMake configured")
    set_tests_properties(example_gmsh_slope PROPERTIES SKIP_REGULAR_EXPRESSION "skipped: gmsh"
                                                       LABELS "example;no_sanitize")
  endif()
  return()
endif()
set(slope_msh ${CMAKE_CURRENT_BINARY_DIR}/slope.msh)
set(slope_materials ${CMAKE_CURRENT_BINARY_DIR}/slope.materials)
add_custom_command(
  OUTPUT ${slope_msh} ${slope_materials}
  COMMAND ${BPCM_GMSH} -2 -format msh41 ${CMAKE_CURRENT_SOURCE_DIR}/slope.geo -o ${slope_msh}
          > ${CMAKE_CURRENT_BINARY_DIR}/gmsh.log 2>&1
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/slope.materials ${slope_materials}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/slope.geo ${CMAKE_CURRENT_SOURCE_DIR}/slope.materials
  COMMENT "Meshing examples/gmsh_slope/slope.geo with gmsh")
add_custom_target(gmsh_slope_mesh DEPENDS ${slope_msh} ${slope_materials})
add_dependencies(gmsh_slope gmsh_slope_mesh)
target_compile_definitions(gmsh_slope PRIVATE BPCM_GMSH_SLOPE_MESH="${slope_msh}")

# A short run of the shipped slope (check_run.cmake): the closing line, mass kept, the free
# material's centre of mass come down, and points.csv with a row per sample for P1-P3.
if(BPCM_BUILD_TESTS)
  add_test(NAME example_gmsh_slope
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:gmsh_slope>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/check
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_run.cmake)
  set_tests_properties(example_gmsh_slope PROPERTIES LABELS "example;no_sanitize")
endif()
