# One folder per tool executable; shell tools (test, demo, spy, ...) live beside them.
file(GLOB MS_TOOL_DIRS CONFIGURE_DEPENDS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT MS_TOOL_DIRS)
foreach(dir ${MS_TOOL_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
