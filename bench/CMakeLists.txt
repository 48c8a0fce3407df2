# One Google Benchmark executable per bench/bpcm_bench_<family>.cpp.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bpcm_bench_*.cpp)
foreach(source IN LISTS bench_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE bpcm::bpcm benchmark::benchmark)
  if(TARGET bpcm::cgal)
    target_link_libraries(${name} PRIVATE bpcm::cgal)
  endif()
  if(OpenMP_CXX_FOUND)
    target_link_libraries(${name} PRIVATE OpenMP::OpenMP_CXX)
  endif()
  target_compile_options(${name} PRIVATE ${bpcm_warnings} -march=native)
endforeach()
# The model benchmark steps the scenes of the landslide examples.
target_include_directories(bpcm_bench_model PRIVATE ${PROJECT_SOURCE_DIR}/examples
                                                    ${PROJECT_SOURCE_DIR}/examples/common)
