cmake_minimum_required(VERSION 3.25)
project(bpcm VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only block-particle coupled FEM/DEM library for landslides")

# Tests, benchmarks and examples only when bpcm is the top-level project, so that a consumer
# using add_subdirectory or FetchContent gets the library targets alone.
set(bpcm_is_top ${PROJECT_IS_TOP_LEVEL})
option(BPCM_BUILD_TESTS "Build the bpcm tests" ${bpcm_is_top})
option(BPCM_BUILD_BENCHMARKS "Build the bpcm benchmarks" ${bpcm_is_top})
option(BPCM_BUILD_EXAMPLES "Build the bpcm examples" ${bpcm_is_top})
option(BPCM_WITH_CGAL "Provide the optional bpcm::cgal target" ON)
option(BPCM_WITH_MPI "Provide the optional bpcm::mpi target (domain decomposition over MPI)" ON)
option(BPCM_SANITIZE "Build tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(bpcm INTERFACE)
add_library(bpcm::bpcm ALIAS bpcm)
target_compile_features(bpcm INTERFACE cxx_std_20)
target_include_directories(bpcm INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(bpcm INTERFACE Eigen3::Eigen)
set(bpcm_targets bpcm)

if(BPCM_WITH_CGAL)
  find_package(CGAL QUIET)
  if(CGAL_FOUND)
    add_library(bpcm_cgal INTERFACE)
    add_library(bpcm::cgal ALIAS bpcm_cgal)
    set_target_properties(bpcm_cgal PROPERTIES EXPORT_NAME cgal)
    target_link_libraries(bpcm_cgal INTERFACE bpcm CGAL::CGAL)
    target_compile_definitions(bpcm_cgal INTERFACE BPCM_HAS_CGAL=1)
    list(APPEND bpcm_targets bpcm_cgal)
  else()
    message(STATUS "bpcm: CGAL not found, the bpcm::cgal component is not provided")
  endif()
endif()

# MPI (Debian's libopenmpi-dev): the decomposed engine of include/bpcm/mpi/ (docs/mpi.md). The
# library itself stays header-only and builds without it.
if(BPCM_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    add_library(bpcm_mpi INTERFACE)
    add_library(bpcm::mpi ALIAS bpcm_mpi)
    set_target_properties(bpcm_mpi PROPERTIES EXPORT_NAME mpi)
    target_link_libraries(bpcm_mpi INTERFACE bpcm MPI::MPI_CXX)
    target_compile_definitions(bpcm_mpi INTERFACE BPCM_HAS_MPI=1)
    list(APPEND bpcm_targets bpcm_mpi)
  else()
    message(STATUS "bpcm: MPI not found, the bpcm::mpi component is not provided")
  endif()
endif()

# ---- install and export: find_package(bpcm CONFIG REQUIRED [COMPONENTS cgal mpi]) ----
include(CMakePackageConfigHelpers)
install(TARGETS ${bpcm_targets} EXPORT bpcmTargets)
install(DIRECTORY include/bpcm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(bpcm_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/bpcm)
install(EXPORT bpcmTargets NAMESPACE bpcm:: DESTINATION ${bpcm_cmake_dir})
configure_package_config_file(cmake/bpcmConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/bpcmConfig.cmake INSTALL_DESTINATION ${bpcm_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/bpcmConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/bpcmConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/bpcmConfigVersion.cmake
        DESTINATION ${bpcm_cmake_dir})

if(bpcm_is_top)
  # Warnings as errors for everything this project builds itself (not for consumers).
  set(bpcm_warnings -Wall -Wextra -Wpedantic -Werror)
  # Square roots that need not set errno, and floating-point operations that may be computed
  # speculatively (no trapping exceptions): without them GCC cannot vectorise the batched contact
  # kernels (law/contact_batch.hpp), whose selects it otherwise keeps as branches. Results are
  # unchanged (IEEE arithmetic, no reassociation); consumers who want the vector kernels add
  # the same two flags.
  add_compile_options(-fno-math-errno -fno-trapping-math)
  find_package(OpenMP)
  if(BPCM_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                        -fno-sanitize-recover=all)
    add_link_options(-fsanitize=address,undefined)
  endif()
endif()

# The examples' command lines (examples/common/cli.hpp) are parsed by CLI11, header-only
# (Debian's libcli11-dev); the tests that build the examples' scenes include it too. The library
# itself does not need it.
if(BPCM_BUILD_TESTS OR BPCM_BUILD_EXAMPLES)
  find_package(CLI11 2.1 CONFIG REQUIRED)
endif()

# The scenes the examples run and the tests and benchmarks check (examples/scenes/: the paper's
# slopes, the sliding particle, the block on an incline, the uniaxial test) as one header-only
# target, included as "scenes/<name>.hpp"; examples/common/ (command line, restart) beside them.
if(BPCM_BUILD_TESTS OR BPCM_BUILD_EXAMPLES OR BPCM_BUILD_BENCHMARKS)
  add_library(bpcm_scenes INTERFACE)
  target_include_directories(bpcm_scenes INTERFACE ${PROJECT_SOURCE_DIR}/examples
                                                   ${PROJECT_SOURCE_DIR}/examples/common)
  target_link_libraries(bpcm_scenes INTERFACE bpcm::bpcm)
endif()

if(BPCM_BUILD_TESTS)
  enable_testing()
  # Everything a test runs, and nothing else: `make test` builds this target, not `all`, so that
  # benchmarks and examples that no test runs cost a test run nothing (tests/ and examples/ add
  # to it).
  add_custom_target(bpcm_test_programs)
  add_subdirectory(tests)
endif()
if(BPCM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(BPCM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
