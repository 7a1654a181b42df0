# Simulator library (physics, sensors, scenario loader: no LCM transport) and ms-sim.
set(MS_SIM_SOURCES src/scenario.cpp src/world.cpp)

# The CPU renderer (sim/render, built by its own owner against render.h). Used when an
# implementation is present; otherwise the cart camera is not published.
set(MS_SIM_RENDER OFF)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
if(NOT TARGET ms_render)
  file(GLOB MS_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp)
  if(MS_RENDER_SOURCES)
    add_library(ms_render ${MS_RENDER_SOURCES})
    target_include_directories(ms_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/render)
    target_link_libraries(ms_render PUBLIC Eigen3::Eigen opencv_core opencv_imgproc)
  endif()
endif()

add_library(ms_sim ${MS_SIM_SOURCES})
target_include_directories(ms_sim PUBLIC include)
target_link_libraries(ms_sim PUBLIC ms::common PkgConfig::ODE)
if(TARGET ms_render)
  target_link_libraries(ms_sim PUBLIC ms_render)
  target_include_directories(ms_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/render)
  target_compile_definitions(ms_sim PRIVATE MS_SIM_HAVE_RENDER=1)
endif()
add_library(ms::sim ALIAS ms_sim)

add_executable(ms-sim src/main.cpp)
target_link_libraries(ms-sim PRIVATE ms_sim)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
