# Renderer unit tests. The library lives in sim/render; build it here when the sim folder
# has not added it already.
if(NOT TARGET ms_render)
  add_subdirectory(${CMAKE_SOURCE_DIR}/sim/render ${CMAKE_BINARY_DIR}/sim_render)
endif()

ms_add_gtest(test_render test_render.cpp LIBS ms_render LABELS unit)
