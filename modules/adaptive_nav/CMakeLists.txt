# Pure law library (no LCM) + the ms-adaptive-nav process + its benchmark.
add_library(ms_adaptive_nav nav_law.cpp controller.cpp)
target_include_directories(ms_adaptive_nav PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ms_adaptive_nav PUBLIC ms::common)

add_executable(ms-adaptive-nav main.cpp)
target_link_libraries(ms-adaptive-nav PRIVATE ms_adaptive_nav)
