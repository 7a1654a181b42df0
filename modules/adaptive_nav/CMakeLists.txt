# Pure law library (no LCM) + the ms-adaptive-nav process + its benchmark.
add_library(ms_adaptive_nav nav_law.cpp controller.cpp)
target_include_directories(ms_adaptive_nav PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ms_adaptive_nav PUBLIC ms::common)

add_executable(ms-adaptive-nav main.cpp)
target_link_libraries(ms-adaptive-nav PRIVATE ms_adaptive_nav)

# ms-diffdrive-plot uses ms-report's plotting helper (tools/report), which is configured
# after the modules: define it at the end of the top-level directory, when it exists.
function(ms_adaptive_nav_plot_target)
  if(TARGET ms_report_lib)
    add_executable(ms-diffdrive-plot ${MS_ADAPTIVE_NAV_DIR}/plot/diffdrive_plot.cpp)
    target_link_libraries(ms-diffdrive-plot PRIVATE ms_report_lib ms::common)
  endif()
endfunction()
set(MS_ADAPTIVE_NAV_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL ms_adaptive_nav_plot_target)
