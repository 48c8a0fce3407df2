# One test executable per module folder (tests/<module>/*.cpp), one CTest entry each, so that a
# CI run stays short and new test files need no CMake edits. Each module compiles as one
# translation unit (a unity build): its files instantiate the same model, block and particle
# templates, which one TU compiles once. On this project's 2-core machine that cuts the test
# compile to about half (docs/testing.md); BPCM_UNITY_TESTS=OFF builds file by file, which
# rebuilds less after an edit to one test file. Helpers shared by several files of a module
# live in tests/*.hpp (support.hpp, model_config.hpp), not in each file's anonymous namespace.
find_package(doctest REQUIRED)
option(BPCM_UNITY_TESTS "Compile each test module as one translation unit" ON)
# Debian's interpreter, which has python3-meshio (the independent VTK reader the io tests use).
find_program(BPCM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)

add_library(bpcm_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(bpcm_doctest_main PUBLIC doctest::doctest bpcm::bpcm)
target_compile_options(bpcm_doctest_main PRIVATE ${bpcm_warnings})

# bpcm_module_test(<module> [LINK targets...] [LABELS labels...])
function(bpcm_module_test module)
  cmake_parse_arguments(arg "" "" "LINK;LABELS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target bpcm_test_${module})
  add_executable(${target} ${sources})
  add_dependencies(bpcm_test_programs ${target})
  if(BPCM_UNITY_TESTS)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  # bpcm_scenes: the examples' scenes (examples/scenes/) that some tests check.
  target_link_libraries(${target} PRIVATE bpcm_doctest_main doctest::doctest bpcm::bpcm
                                          bpcm_scenes ${arg_LINK})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE ${bpcm_warnings})
  target_compile_definitions(${target} PRIVATE
    BPCM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    BPCM_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}"
    BPCM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BPCM_PYTHON="${BPCM_PYTHON}")
  if(OpenMP_CXX_FOUND)
    target_link_libraries(${target} PRIVATE OpenMP::OpenMP_CXX)
  endif()
  # The sanitizer stage leaves out the test cases of the suite release_only: long physics runs
  # whose code paths lighter cases also take (docs/testing.md).
  if(BPCM_SANITIZE)
    add_test(NAME ${module} COMMAND ${target} --test-suite-exclude=release_only)
  else()
    add_test(NAME ${module} COMMAND ${target})
  endif()
  set_tests_properties(${module} PROPERTIES LABELS "unit;${arg_LABELS}")
endfunction()

# The longest compiles first: make -j starts them in this order, so the two cores of a CI
# machine finish together instead of one of them compiling the coupled-model module alone.
bpcm_module_test(couple)
bpcm_module_test(io)
bpcm_module_test(particle)
bpcm_module_test(block)
bpcm_module_test(detect)
bpcm_module_test(core)
if(TARGET bpcm::cgal)
  bpcm_module_test(cgal LINK bpcm::cgal)
  # Its cases run in a second; its compile is CGAL's templates, which -O1 builds in about half the
  # time of -O3 (docs/testing.md).
  target_compile_options(bpcm_test_cgal PRIVATE -O1)
endif()

# ---- the decomposed engine under mpirun (label mpi: `ctest -L '^mpi$'` runs them alone) ----
# One executable, started on 1 to 4 ranks (more ranks than this project's 2 cores: OpenMPI's
# --oversubscribe); each rank runs the one-rank system beside the decomposed one and compares.
if(TARGET bpcm::mpi)
  file(GLOB mpi_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/*.cpp)
  add_executable(bpcm_test_mpi ${mpi_sources})
  add_dependencies(bpcm_test_programs bpcm_test_mpi)
  if(BPCM_UNITY_TESTS)
    set_target_properties(bpcm_test_mpi PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  target_link_libraries(bpcm_test_mpi PRIVATE doctest::doctest bpcm::mpi)
  if(OpenMP_CXX_FOUND)
    target_link_libraries(bpcm_test_mpi PRIVATE OpenMP::OpenMP_CXX)  # ranks × threads
  endif()
  target_compile_options(bpcm_test_mpi PRIVATE ${bpcm_warnings})
  foreach(ranks 1 2 3 4)
    add_test(NAME mpi_ranks_${ranks}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe
                     ${MPIEXEC_PREFLAGS} $<TARGET_FILE:bpcm_test_mpi> ${MPIEXEC_POSTFLAGS})
    # As root OpenMPI needs the two variables; one OpenMP thread per rank (the ranks share the
    # cores). PROCESSORS lets `ctest -j` count the ranks.
    set(slots ${ranks})
    if(slots GREATER 2)
      set(slots 2)
    endif()
    set_tests_properties(mpi_ranks_${ranks} PROPERTIES LABELS "mpi;no_sanitize" PROCESSORS ${slots}
      TIMEOUT 600
      ENVIRONMENT
      "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
  endforeach()
endif()

# ---- every public header compiles on its own (one TU each) and all together (ODR) ----
# A compile-time property: the sanitizer build skips it (BPCM_HEADER_TEST=OFF) to save CI time.
option(BPCM_HEADER_TEST "Build the header self-containment test" ON)
if(BPCM_HEADER_TEST)
file(GLOB_RECURSE bpcm_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
     ${PROJECT_SOURCE_DIR}/include/bpcm/*.hpp)
set(header_sources "")
set(all_includes "")
foreach(header IN LISTS bpcm_headers)
  if(header MATCHES "^bpcm/cgal" AND NOT TARGET bpcm::cgal)
    continue()
  endif()
  if(header MATCHES "^bpcm/mpi" AND NOT TARGET bpcm::mpi)
    continue()
  endif()
  string(MAKE_C_IDENTIFIER ${header} id)
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/headers/${id}.cpp)
  file(CONFIGURE OUTPUT ${tu} CONTENT "#include \"${header}\"\n#include \"${header}\"\n")
  list(APPEND header_sources ${tu})
  string(APPEND all_includes "#include \"${header}\"\n")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/headers/all_headers.cpp
     CONTENT "${all_includes}int main() { return 0; }\n")
add_executable(bpcm_test_headers ${header_sources} ${CMAKE_CURRENT_BINARY_DIR}/headers/all_headers.cpp)
target_link_libraries(bpcm_test_headers PRIVATE bpcm::bpcm)
if(TARGET bpcm::cgal)
  target_link_libraries(bpcm_test_headers PRIVATE bpcm::cgal)
endif()
if(TARGET bpcm::mpi)
  target_link_libraries(bpcm_test_headers PRIVATE bpcm::mpi)
endif()
# Compiling is the test: no optimisation needed, which keeps ~100 translation units quick.
target_compile_options(bpcm_test_headers PRIVATE ${bpcm_warnings} -O0)
add_dependencies(bpcm_test_programs bpcm_test_headers)
add_test(NAME headers COMMAND bpcm_test_headers)
set_tests_properties(headers PROPERTIES LABELS "unit")
endif()

# ---- no header includes one of a higher layer (docs/architecture.md) ----
add_test(NAME layers COMMAND ${BPCM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
                             ${PROJECT_SOURCE_DIR}/include)
set_tests_properties(layers PROPERTIES LABELS "unit")
# The README's model excerpt is still in the tutorial program it is taken from (which ctest
# compiles and runs as step-01).
add_test(NAME readme_snippet COMMAND ${BPCM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_readme_snippet.py
         ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/examples/tutorial/step-01/main.cpp)
set_tests_properties(readme_snippet PROPERTIES LABELS "unit")

# ---- a wrong configuration must fail to compile with a readable "bpcm:" message ----
file(GLOB compile_fail_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/*.cpp)
foreach(source IN LISTS compile_fail_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(bpcm_compile_fail_${name} EXCLUDE_FROM_ALL ${source})
  target_link_libraries(bpcm_compile_fail_${name} PRIVATE bpcm::bpcm)
  add_test(NAME compile_fail_${name}
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target bpcm_compile_fail_${name})
  # The expected diagnostic is the first line of the source file: `// expect: <text>`.
  file(STRINGS ${source} expect_line LIMIT_COUNT 1 REGEX "^// expect: ")
  string(REGEX REPLACE "^// expect: " "" expect "${expect_line}")
  set_tests_properties(compile_fail_${name} PROPERTIES
    PASS_REGULAR_EXPRESSION "${expect}" LABELS "compile_fail;no_sanitize")
endforeach()

# ---- packaging: install into a temporary prefix and build a consumer against it ----
add_test(NAME package
         COMMAND ${CMAKE_COMMAND}
           -DBPCM_SOURCE_DIR=${PROJECT_SOURCE_DIR}
           -DBPCM_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_work
           -DBPCM_WITH_CGAL=$<IF:$<TARGET_EXISTS:bpcm::cgal>,ON,OFF>
           -DBPCM_WITH_MPI=$<IF:$<TARGET_EXISTS:bpcm::mpi>,ON,OFF>
           -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_package_test.cmake)
# The MPI consumer runs as a singleton MPI process, which OpenMPI refuses to root without these.
set_tests_properties(package PROPERTIES LABELS "package;no_sanitize" TIMEOUT 600
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
