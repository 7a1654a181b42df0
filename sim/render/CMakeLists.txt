# CPU z-buffer renderer (colour + depth) for the simulated cart camera.
# Added either by sim/CMakeLists.txt or, when the sim folder is absent, by tests/render;
# both guard with if(NOT TARGET ms_render).
add_library(ms_render render.cpp)
target_include_directories(ms_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ms_render PUBLIC Eigen3::Eigen opencv_core opencv_imgproc)
add_library(ms::render ALIAS ms_render)

if(MS_BUILD_BENCHMARKS)
  add_executable(bench_render bench_render.cpp)
  target_link_libraries(bench_render PRIVATE ms_render benchmark::benchmark)
endif()
