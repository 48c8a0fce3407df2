# Each examples/<name>/ folder holds one program with its own CMakeLists.txt, and so does each
# examples/paper/<name>/ (the cases that reproduce the paper's figures). examples/common/
# holds what they share: the command line (cli.hpp on CLI11, landslide_cli.hpp) and
# checkpoint/restart (restart.hpp); examples/scenes/ the scenes that tests check too (the target
# bpcm_scenes, top-level CMakeLists.txt).
link_libraries(bpcm_scenes CLI11::CLI11)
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
