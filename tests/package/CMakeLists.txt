# A tiny consumer of bpcm, built two ways by run_package_test.cmake:
#   find_package from an installed prefix, or add_subdirectory of a source tree (BPCM_SOURCE).
cmake_minimum_required(VERSION 3.25)
project(bpcm_consumer LANGUAGES CXX)
option(CONSUMER_WITH_CGAL "Also use the bpcm::cgal component" OFF)
set(BPCM_SOURCE "" CACHE PATH "bpcm source tree for the add_subdirectory mode")

if(BPCM_SOURCE)
  add_subdirectory(${BPCM_SOURCE} bpcm)
else()
  if(CONSUMER_WITH_CGAL)
    find_package(bpcm 0.1 CONFIG REQUIRED COMPONENTS cgal)
  else()
    find_package(bpcm 0.1 CONFIG REQUIRED)
  endif()
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE bpcm::bpcm)
if(CONSUMER_WITH_CGAL)
  target_link_libraries(consumer PRIVATE bpcm::cgal)
endif()
