# Working corpora for the fuzz tests (see CMakeLists.txt).
foreach(reader gmsh lammps checkpoint)
  file(REMOVE_RECURSE ${BINARY}/corpus_${reader})
  file(MAKE_DIRECTORY ${BINARY}/corpus_${reader})
endforeach()
execute_process(COMMAND ${SEED} ${BINARY}/corpus_checkpoint/seed.bpcm RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "bpcm: writing the checkpoint seed failed (${rc})")
endif()
