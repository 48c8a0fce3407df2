# Each examples/<name>/ folder holds one program with its own CMakeLists.txt. examples/common/
# holds what they share: the command line (cli.hpp) and checkpoint/restart (restart.hpp).
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/common)
file(GLOB example_dirs CONFIGURE_DEPENDS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS example_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
