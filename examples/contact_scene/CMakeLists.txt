add_executable(contact_scene main.cpp)
target_link_libraries(contact_scene PRIVATE bpcm::bpcm)
target_compile_options(contact_scene PRIVATE ${bpcm_warnings})
