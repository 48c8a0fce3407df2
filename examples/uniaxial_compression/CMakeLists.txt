add_executable(uniaxial_compression main.cpp)
target_link_libraries(uniaxial_compression PRIVATE bpcm::bpcm)
target_compile_options(uniaxial_compression PRIVATE ${bpcm_warnings})
target_compile_definitions(uniaxial_compression PRIVATE
  BPCM_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
if(OpenMP_CXX_FOUND)
  target_link_libraries(uniaxial_compression PRIVATE OpenMP::OpenMP_CXX)
endif()
