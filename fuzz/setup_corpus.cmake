# Working corpora for the fuzz tests (see CMakeLists.txt).
foreach(reader gmsh lammps checkpoint)
  file(REMOVE_RECURSE ${BINARY}/corpus_${reader})
  file(MAKE_DIRECTORY ${BINARY}/corpus_${reader})
endforeach()
# The checkpoint fuzz target writes the seed itself (BPCM_FUZZ_WRITE_SEED, fuzz_checkpoint.cpp).
execute_process(COMMAND ${CMAKE_COMMAND} -E env
                        BPCM_FUZZ_WRITE_SEED=${BINARY}/corpus_checkpoint/seed.bpcm ${SEED}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "bpcm: writing the checkpoint seed failed (${rc})")
endif()
