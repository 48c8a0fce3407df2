# The tutorial (docs/tutorial.md): five short programs in the style of deal.II's step-N, each a
# ctest of the same name that passes when the program's own closed-form check does (exit 0).
# Each runs for a second or less; they are compiled at -O1, which saves a sixth of their
# compile against -O2 (docs/tutorial.md) and is all the speed they need.
foreach(step IN ITEMS step-01 step-02 step-03 step-04 step-05)
  add_executable(${step} ${step}/main.cpp)
  target_link_libraries(${step} PRIVATE bpcm::bpcm)
  target_compile_options(${step} PRIVATE ${bpcm_warnings} -O1)
  if(BPCM_BUILD_TESTS)
    # Each runs in a folder of its own (step-05 writes its output there).
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/run/${step})
    add_test(NAME ${step} COMMAND ${step} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/run/${step})
    set_tests_properties(${step} PROPERTIES LABELS "example;tutorial")
  endif()
endforeach()
