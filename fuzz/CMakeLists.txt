# libFuzzer targets for the Gmsh, LAMMPS-data and checkpoint readers. Stand-alone (what
# `make test-fuzz` runs):
#   CXX=clang++ cmake -S fuzz -B build/fuzz && cmake --build build/fuzz -j2
#   ctest --test-dir build/fuzz -L fuzz --output-on-failure -j2
# (or from the main project with `if(BPCM_FUZZ) add_subdirectory(fuzz) endif()`). Each target
# runs a bounded campaign of BPCM_FUZZ_SECONDS as a CTest entry labelled "fuzz". Lean on
# purpose: three translation units at -O1 (the fuzz flags below; no build type is needed, and
# without one the library's assertions stay on), the checkpoint seed written by its own target.
cmake_minimum_required(VERSION 3.20)
if(NOT TARGET bpcm::bpcm)
  project(bpcm_fuzz CXX)
  # The library alone: a nested project builds no tests, benchmarks or examples.
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. bpcm EXCLUDE_FROM_ALL)
  set(bpcm_warnings -Wall -Wextra -Wpedantic -Werror)
  enable_testing()
endif()
option(BPCM_FUZZ "Build the libFuzzer targets (clang)" ON)
if(NOT BPCM_FUZZ)
  return()
endif()
set(BPCM_FUZZ_SECONDS 45 CACHE STRING "Length of each bounded fuzz run (seconds)")
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "bpcm: BPCM_FUZZ needs clang (libFuzzer); configure with CXX=clang++")
endif()
set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1)

foreach(reader gmsh lammps checkpoint)
  set(target bpcm_fuzz_${reader})
  add_executable(${target} fuzz_${reader}.cpp)
  target_link_libraries(${target} PRIVATE bpcm::bpcm)
  # Warnings without -Werror: clang's warning set is not the one the GCC build is held to.
  target_compile_options(${target} PRIVATE -Wall -Wextra ${fuzz_flags})
  target_link_options(${target} PRIVATE ${fuzz_flags})
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus_${reader})
  add_test(NAME fuzz_${reader}
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                   $<TARGET_FILE:${target}> -max_total_time=${BPCM_FUZZ_SECONDS} -timeout=10
                   -rss_limit_mb=2048 -max_len=65536
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/crash_${reader}_ ${corpus}
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${reader})
  set_tests_properties(fuzz_${reader} PROPERTIES LABELS "fuzz;no_sanitize"
                       TIMEOUT 600 FIXTURES_REQUIRED fuzz_corpus)
endforeach()

# Fresh working corpora, seeded with the committed files and, for the checkpoint reader, with a
# checkpoint written by this build (the format depends on the build's type sizes).
add_test(NAME fuzz_corpus_setup
         COMMAND ${CMAKE_COMMAND}
                 -DBINARY=${CMAKE_CURRENT_BINARY_DIR}
                 -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}
                 -DSEED=$<TARGET_FILE:bpcm_fuzz_checkpoint>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/setup_corpus.cmake)
set_tests_properties(fuzz_corpus_setup PROPERTIES FIXTURES_SETUP fuzz_corpus LABELS "fuzz")
